#pragma once
// The articulated human body of the simulator: who a person is (Subject: build and clothes), how
// they stand (Pose: joint angles), where they are (BodyState), and the smooth solids, ground-truth
// joints and upper-body silhouette points that follow from the three.
//
// Frames and conventions (docs/formats.md):
//   - W: world frame, z up, metres. A body stands on the floor z = 0.
//   - Body frame B: origin on the floor below the hip-joint centre, x = the person's right,
//     y = forward (the way pelvis and feet face), z = up. BodyState::yaw_deg is the world yaw
//     psi of B's forward axis: forward = (cos psi, sin psi) in W, counter-clockwise from W's +x.
//     A person facing a camera that sits at G's origin looking along +y has psi = -90
//     (orientation alpha = psi + 90 = 0).
//   - All joint angles are in degrees. "Left" and "right" are the person's own.
//   - Every primitive carries `owner` (the person id) and `part` (a BodyPart value), so callers
//     can tell upper-body solids (is_upper_body) from forearms, hands and legs.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "orient/sim/primitives.hpp"

namespace orient::sim {

enum class Sex : std::uint8_t { female, male };

/// The garment over the torso. Each changes the depth surface, not only the colour.
enum class Top : std::uint8_t {
  tight_shirt,   ///< long-sleeved shirt close to the skin: the body's own shape
  tshirt,        ///< slightly inflated torso, short loose sleeves, bare forearms
  loose_jacket,  ///< inflated torso and sleeves; front and back hang straight to a hem at the hips
  long_coat,     ///< loose jacket plus a skirt from the hips to below the knees, following the legs
};

enum class HairStyle : std::uint8_t {
  short_hair,  ///< a thin cap over the top and back of the skull
  long_hair,   ///< cap plus hair hanging down the back to the shoulder blades
  bun,         ///< cap plus a ball of hair at the back of the crown
  bald,        ///< no hair volume
};

enum class Side : std::uint8_t { left = 0, right = 1 };
inline constexpr std::array<Side, 2> kSides = {Side::left, Side::right};
/// Index of a side in the per-side arrays: left 0, right 1.
constexpr int side_index(Side s) { return static_cast<int>(s); }
/// Sign of a side along the body's x axis (its right): left -1, right +1.
constexpr double lateral_sign(Side s) { return s == Side::left ? -1.0 : 1.0; }

/// One person's build and clothes. Lengths in metres; H below is stature_m.
/// random_subject() draws realistic, correlated values; validate() checks the documented ranges.
struct Subject {
  Sex sex = Sex::male;
  double stature_m = 1.75;          ///< floor to the top of the skull, 1.50..1.95
  double build = 0.4;               ///< 0 = slim .. 1 = heavy: girths, belly, limb thickness
  double shoulder_width_m = 0.405;  ///< biacromial breadth (acromion to acromion), 0.20..0.28 H
  double chest_width_m = 0.31;   ///< ribcage breadth at nipple level, arms excluded, 0.15..0.24 H
  double chest_depth_m = 0.245;  ///< front to back at nipple level, bust included, 0.11..0.20 H
  double bust_m = 0.015;         ///< how far breasts / pectorals stand out of the ribcage, 0..0.09
  double waist_width_m = 0.28;   ///< breadth at the navel, 0.13..0.24 H
  double belly_depth_m = 0.235;  ///< front to back at the navel, 0.09..0.22 H
  double hip_width_m = 0.35;     ///< bitrochanteric breadth at hip-joint height, 0.16..0.26 H
  double arm_length_m = 0.58;    ///< shoulder joint to wrist, 0.29..0.37 H
  double leg_length_ratio = 0.53;  ///< hip-joint height over stature, 0.48..0.57
  double head_height_m = 0.23;     ///< vertex to chin, 0.19..0.26 (and >= 4 cm of neck left)

  Top top = Top::tshirt;
  bool hijab = false;     ///< scarf over head, neck and shoulders; hides the hair
  bool backpack = false;  ///< bag on the upper back with two shoulder straps
  HairStyle hair_style = HairStyle::short_hair;

  /// Colours (BGR) and near-infrared albedos. body_solids() chooses the textures itself (face and
  /// hair on the head, fabric on cloth) and keeps colour_bgr, colour2_bgr and ir_albedo.
  Material skin{{150, 170, 210}, {40, 40, 50}, 0.6f, Texture::plain};
  Material hair{{30, 40, 60}, {30, 40, 60}, 0.35f, Texture::plain};
  Material top_cloth{{160, 90, 40}, {120, 60, 30}, 0.6f, Texture::fabric};  ///< colour2 = stripes
  Material trousers{{90, 60, 40}, {70, 50, 30}, 0.4f, Texture::fabric};
  Material shoes{{30, 30, 30}, {60, 60, 60}, 0.3f, Texture::plain};
  Material scarf{{90, 40, 120}, {70, 30, 100}, 0.55f, Texture::fabric};
  Material bag{{40, 40, 40}, {80, 80, 80}, 0.3f, Texture::fabric};

  /// Throws orient::InvalidParams naming the first field outside its documented range.
  void validate() const;
};

/// A realistic random person: sex-dependent proportions (broader shoulders and deeper ribcage for
/// men, wider hips and a bust for women), stature mostly from population-like normals with a
/// uniform share so the whole 1.50..1.95 range is covered, heavier builds with wider waists and
/// deeper bellies, and every garment, hair style, hijab and backpack represented. Deterministic
/// for a given generator state.
Subject random_subject(std::mt19937_64& rng);

/// Segment lengths and joint offsets derived from a Subject (metres, body frame at rest).
struct Skeleton {
  double hip_height_m = 0.0;        ///< hip-joint centre above the floor, standing straight
  double hip_half_sep_m = 0.0;      ///< hip joint to the midline
  double lumbar_above_hip_m = 0.0;  ///< lumbar (waist) joint above the hip-joint centre
  double neck_above_hip_m = 0.0;    ///< neck joint (base of the neck, between the shoulders)
  double shoulder_half_m = 0.0;     ///< shoulder (gleno-humeral) joint to the midline
  double shoulder_below_neck_m = 0.0;
  double head_above_neck_m = 0.0;  ///< head centre (midway vertex-chin) above the neck joint
  double upper_arm_m = 0.0, forearm_m = 0.0, hand_m = 0.0;
  double thigh_m = 0.0, shin_m = 0.0;
  double ankle_height_m = 0.0;  ///< ankle joint above the sole
  double foot_length_m = 0.0;
  double heel_behind_ankle_m = 0.0;
};
Skeleton skeleton(const Subject& subject);

/// Arm joint angles, degrees. The upper arm is placed by R_chest * Ry(-s abd) * Rx(flex) *
/// Rz(s rot), with s = lateral_sign(side): flexion first (about the chest's right axis), then
/// abduction (about its forward axis), then rotation about the arm itself. So abduction moves a
/// hanging or forward-raised arm outward, but an overhead arm (flexion > 90) inward; flexion 40
/// with abduction 90 points horizontally, 40 degrees forward of straight out.
struct ArmPose {
  double shoulder_flexion_deg = 0.0;    ///< forward raise: 0 hanging, 90 ahead, 180 up; < 0 back
  double shoulder_abduction_deg = 0.0;  ///< sideways raise: 90 = horizontal out to the side
  /// Internal rotation about the upper arm: + swings a bent forearm toward the belly.
  double shoulder_rotation_deg = 0.0;
  double elbow_flexion_deg = 0.0;  ///< 0 straight .. ~150; the forearm bends toward the palm side
};

/// Leg joint angles, degrees, measured in the upright body frame B (not the tilted pelvis), so
/// pelvis tilt does not move the feet: R_thigh = R_B * Ry(-s abd) * Rx(flex) * Rz(s rot).
struct LegPose {
  double hip_flexion_deg = 0.0;    ///< thigh forward (+) or back (-)
  double hip_abduction_deg = 0.0;  ///< thigh outward (+) or across the midline (-)
  double hip_rotation_deg = 0.0;   ///< internal rotation: + turns the toes inward
  double knee_flexion_deg = 0.0;   ///< 0 straight, + bends the shin back
  /// Dorsiflexion: + lifts the toes; 0 = foot at a right angle to the shin.
  double ankle_flexion_deg = 0.0;
};

/// Joint angles in degrees (pelvis height in metres). Pose{} is the anatomical zero: straight,
/// arms hanging vertically (they may touch the hips); rest_pose() is a natural standing posture.
struct Pose {
  double pelvis_height_m = 0.0;  ///< hip-joint centre above its standing height (gait bob: < 0)
  /// Forward pitch of the pelvis and everything above it, about the hip axis.
  double pelvis_tilt_deg = 0.0;
  double spine_lean_deg = 0.0;  ///< forward bend of the chest at the lumbar joint
  double spine_side_deg = 0.0;  ///< side bend of the chest, + toward the person's right
  /// Chest yaw relative to the pelvis, + counter-clockwise seen from above (toward the left).
  double spine_twist_deg = 0.0;
  double neck_yaw_deg = 0.0;     ///< head yaw vs the chest, + counter-clockwise (looking left)
  double neck_pitch_deg = 0.0;   ///< + looking down
  std::array<ArmPose, 2> arm{};  ///< by side_index(Side)
  std::array<LegPose, 2> leg{};  ///< by side_index(Side)
};

/// Standing straight with the arms hanging just clear of the hips and elbows slightly bent.
Pose rest_pose(const Subject& subject);

/// Where a body is and how it is posed.
struct BodyState {
  /// Floor point below the hip-joint centre, W.
  Eigen::Vector2d floor_xy = Eigen::Vector2d::Zero();
  /// psi in W of the pelvis / feet forward axis: forward = (cos psi, sin psi).
  double yaw_deg = 0.0;
  Pose pose;
};

/// Body part ids (Primitive::part). Left/right pairs are adjacent: the right id = left id + 1.
enum class BodyPart : int {
  head = 1,  ///< skull (hair texture) and face (face texture) ellipsoids
  nose,
  face_detail,  ///< brow ridge and chin
  hair,         ///< hair volume: cap, long hair, bun
  neck,
  chest,          ///< shoulder girdle, upper chest, ribcage, breasts / pectorals, shoulder blades
  abdomen,        ///< waist and belly
  pelvis,         ///< pelvis and buttocks (partly below the hip joints)
  left_shoulder,  ///< deltoid
  right_shoulder,
  left_upper_arm,  ///< with a t-shirt's sleeve
  right_upper_arm,
  left_forearm,
  right_forearm,
  left_hand,
  right_hand,
  left_thigh,
  right_thigh,
  left_shin,
  right_shin,
  left_foot,
  right_foot,
  jacket,      ///< the straight-hanging front/back of a loose jacket or coat
  coat_skirt,  ///< a long coat below the hips
  hijab,
  backpack,  ///< bag and straps
};
/// The part of `left_part`'s pair on `side` (e.g. left_upper_arm -> right_upper_arm).
constexpr BodyPart sided(BodyPart left_part, Side side) {
  return static_cast<BodyPart>(static_cast<int>(left_part) + side_index(side));
}
/// True for the parts the upper-body box covers: head, hair, neck, torso, shoulders, upper arms
/// and what is worn on them (jacket, coat, hijab, backpack); false for forearms, hands and legs.
bool is_upper_body(int part);

/// The body's solids in W: 32-48 (37 on average) ellipsoids, round cones and boxes, with owner =
/// `owner` and part = a BodyPart. The skull/face ellipsoids have axes col(1) = the face's forward
/// direction and col(2) = up, so the renderer paints the face (Texture::face) on the front.
Solids body_solids(const Subject& subject, const BodyState& state, int owner);

/// The 14 ground-truth joints in W, in the order of orient::kJointNames: head (centre, midway
/// between vertex and chin), neck (base, between the shoulders), shoulders, elbows, hands (palm
/// centre), hips (hip-joint centres), knees, feet (ankle joints).
std::array<Eigen::Vector3d, 14> body_joints(const Subject& subject, const BodyState& state);

/// The person's position label: the centre of the torso's volume on the body axis, midway between
/// the hip-joint centre and the middle of the shoulder line, W.
Eigen::Vector3d torso_centre(const Subject& subject, const BodyState& state);

/// Unit floor direction (W) the chest faces: the pelvis yaw plus spine twist. The orientation
/// label is alpha = atan2(d_x, -d_y) of this direction expressed in G.
Eigen::Vector2d facing_direction(const Subject& subject, const BodyState& state);

/// Points on the surfaces of the upper-body solids (is_upper_body), clipped below the horizontal
/// plane through the hip-joint centre, including the points where the surfaces cross that plane:
/// from the top of the head (or hair / hijab) down to hip-joint level, across head, shoulders,
/// torso and upper arms (docs/formats.md's upper-body box). About 30 000 points; the bounding
/// rectangle of their projection matches the exact one to 0.1 px for a person 1.5 m from a
/// 525 px camera (tested against exact slices).
std::vector<Eigen::Vector3d> upper_body_points(const Subject& subject, const BodyState& state);

/// Leg angles that put the ankle of `side` at `ankle_w` (W) with the foot pointing along
/// `foot_forward_w` (its yaw aims the knee; its pitch sets the ankle), for the pelvis given by
/// `state` (floor_xy, yaw_deg, pose.pelvis_height_m). An unreachable ankle gets the straight leg
/// pointing at it. The rest of `state.pose` is ignored.
LegPose solve_leg(const Subject& subject, const BodyState& state, Side side,
                  const Eigen::Vector3d& ankle_w, const Eigen::Vector3d& foot_forward_w);

}  // namespace orient::sim
