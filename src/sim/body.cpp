#include "orient/sim/body.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// Reference stature and head height the fixed anatomical offsets below were measured for.
constexpr double kRefStatureM = 1.75;
constexpr double kRefHeadM = 0.235;
constexpr double kNeckHeightRel = 0.818;  // neck joint (acromion level) over stature
constexpr double kTrousersM = 0.006;      // trousers over the skin

Matrix3d rot_x(double deg) {
  return Eigen::AngleAxisd(deg2rad(deg), Vector3d::UnitX()).toRotationMatrix();
}
Matrix3d rot_y(double deg) {
  return Eigen::AngleAxisd(deg2rad(deg), Vector3d::UnitY()).toRotationMatrix();
}
Matrix3d rot_z(double deg) {
  return Eigen::AngleAxisd(deg2rad(deg), Vector3d::UnitZ()).toRotationMatrix();
}

/// A rigid frame: columns of r = right, forward, up; o = origin, all in W.
struct Frame {
  Matrix3d r = Matrix3d::Identity();
  Vector3d o = Vector3d::Zero();
  Vector3d at(double x, double y, double z) const { return o + r * Vector3d(x, y, z); }
};

/// Every frame and joint of one posed body.
struct Kinematics {
  Skeleton sk{};
  Frame body, pelvis, mid, chest, head;  // mid: the abdomen, half-way through the spine's bend
  Vector3d neck = Vector3d::Zero();
  std::array<Vector3d, 2> shoulder, elbow, wrist, hand, hip, knee, ankle;
  std::array<Matrix3d, 2> upper_arm, forearm, thigh, shin, foot;
};

/// Limb frame for the documented angle order R * Ry(-s a) * Rx(f) * Rz(s r).
Matrix3d limb_rotation(double flexion, double abduction, double rotation, Side side) {
  const double s = lateral_sign(side);
  return rot_y(-s * abduction) * rot_x(flexion) * rot_z(s * rotation);
}

Kinematics kinematics(const Subject& subject, const BodyState& state) {
  Kinematics k;
  k.sk = skeleton(subject);
  const Skeleton& sk = k.sk;
  const Pose& p = state.pose;
  const double scale = subject.stature_m / kRefStatureM;

  k.body.r = rot_z(state.yaw_deg - 90.0);  // columns: right, forward = (cos psi, sin psi), up
  k.body.o = Vector3d(state.floor_xy.x(), state.floor_xy.y(), 0.0);
  k.pelvis.r = k.body.r * rot_x(-p.pelvis_tilt_deg);
  k.pelvis.o = k.body.at(0.0, 0.0, sk.hip_height_m + p.pelvis_height_m);

  const Matrix3d spine =
      rot_z(p.spine_twist_deg) * rot_x(-p.spine_lean_deg) * rot_y(p.spine_side_deg);
  const Vector3d lumbar = k.pelvis.at(0.0, 0.0, sk.lumbar_above_hip_m);
  k.chest = {k.pelvis.r * spine, lumbar};
  const Eigen::Quaterniond half =
      Eigen::Quaterniond::Identity().slerp(0.5, Eigen::Quaterniond(spine));
  k.mid = {k.pelvis.r * half.toRotationMatrix(), lumbar};

  const double neck_z = sk.neck_above_hip_m - sk.lumbar_above_hip_m;
  k.neck = k.chest.at(0.0, 0.0, neck_z);
  k.head.r = k.chest.r * rot_z(p.neck_yaw_deg) * rot_x(-p.neck_pitch_deg);
  k.head.o = k.neck + k.head.r * Vector3d(0.0, 0.015 * scale, sk.head_above_neck_m);

  for (Side side : kSides) {
    const int i = side_index(side);
    const double s = lateral_sign(side);
    const ArmPose& a = p.arm[i];
    k.shoulder[i] = k.chest.at(s * sk.shoulder_half_m, 0.0, neck_z - sk.shoulder_below_neck_m);
    k.upper_arm[i] = k.chest.r * limb_rotation(a.shoulder_flexion_deg, a.shoulder_abduction_deg,
                                               a.shoulder_rotation_deg, side);
    k.elbow[i] = k.shoulder[i] - k.upper_arm[i].col(2) * sk.upper_arm_m;
    k.forearm[i] = k.upper_arm[i] * rot_x(a.elbow_flexion_deg);
    k.wrist[i] = k.elbow[i] - k.forearm[i].col(2) * sk.forearm_m;
    k.hand[i] = k.wrist[i] - k.forearm[i].col(2) * (0.4 * sk.hand_m);

    const LegPose& l = p.leg[i];
    k.hip[i] = k.pelvis.o + k.body.r.col(0) * (s * sk.hip_half_sep_m);
    k.thigh[i] =
        k.body.r * limb_rotation(l.hip_flexion_deg, l.hip_abduction_deg, l.hip_rotation_deg, side);
    k.knee[i] = k.hip[i] - k.thigh[i].col(2) * sk.thigh_m;
    k.shin[i] = k.thigh[i] * rot_x(-l.knee_flexion_deg);
    k.ankle[i] = k.knee[i] - k.shin[i].col(2) * sk.shin_m;
    k.foot[i] = k.shin[i] * rot_x(l.ankle_flexion_deg);
  }
  return k;
}

// ---- primitive builders -------------------------------------------------------------------

Primitive ellipsoid(const Vector3d& centre, const Matrix3d& frame, const Vector3d& semi,
                    const Material& m, BodyPart part) {
  Primitive p;
  p.shape = Shape::ellipsoid;
  p.p0 = centre;
  p.axes = frame * semi.asDiagonal();
  p.material = m;
  p.part = static_cast<int>(part);
  return p;
}

Primitive ellipsoid(const Frame& f, const Vector3d& centre_local, const Vector3d& semi,
                    const Material& m, BodyPart part) {
  return ellipsoid(f.at(centre_local.x(), centre_local.y(), centre_local.z()), f.r, semi, m, part);
}

Primitive capsule(const Vector3d& a, double ra, const Vector3d& b, double rb, const Material& m,
                  BodyPart part) {
  Primitive p;
  p.shape = Shape::capsule;
  p.p0 = a;
  p.p1 = b;
  p.r0 = ra;
  p.r1 = rb;
  p.material = m;
  p.part = static_cast<int>(part);
  return p;
}

Primitive box(const Vector3d& centre, const Matrix3d& frame, const Vector3d& half,
              const Material& m, BodyPart part) {
  Primitive p;
  p.shape = Shape::box;
  p.p0 = centre;
  p.axes = frame * half.asDiagonal();
  p.material = m;
  p.part = static_cast<int>(part);
  return p;
}

/// Frame whose up axis runs from `bottom` to `top` and whose right axis is as close as possible
/// to `right_hint`: for solids spanning two frames (long hair from head to back).
Matrix3d frame_between(const Vector3d& bottom, const Vector3d& top, const Vector3d& right_hint) {
  const Vector3d up = (top - bottom).normalized();
  const Vector3d right = (right_hint - right_hint.dot(up) * up).normalized();
  Matrix3d r;
  r.col(0) = right;
  r.col(1) = up.cross(right);
  r.col(2) = up;
  return r;
}

/// Front (+y) or back (-y) surface of an axis-aligned local ellipsoid at (x, z); NaN off it.
double ellipsoid_y(const Vector3d& c, const Vector3d& semi, double x, double z, double dir) {
  const double q = 1.0 - std::pow((x - c.x()) / semi.x(), 2) - std::pow((z - c.z()) / semi.z(), 2);
  return q < 0.0 ? std::nan("") : c.y() + dir * semi.y() * std::sqrt(q);
}

Material with_texture(const Material& m, Texture t) {
  Material out = m;
  out.texture = t;
  return out;
}

/// How much a garment adds to the skin surface.
struct Fit {
  double torso_m;     ///< added to the torso's semi-axes
  double sleeve_m;    ///< added to the arm radii where sleeves reach
  bool long_sleeves;  ///< sleeves to the wrists (else short t-shirt sleeves)
  bool drape;         ///< straight-hanging front and back down to the hem
  bool skirt;         ///< long coat below the hem
};

Fit fit_of(Top top) {
  switch (top) {
    case Top::tight_shirt:
      return {0.004, 0.003, true, false, false};
    case Top::tshirt:
      return {0.010, 0.014, false, false, false};
    case Top::loose_jacket:
      return {0.025, 0.020, true, true, false};
    case Top::long_coat:
      return {0.030, 0.024, true, true, true};
  }
  return {0.0, 0.0, true, false, false};
}

/// The person's limb radii (metres): thicker for heavier builds, sex-specific.
struct Girths {
  double neck, upper_arm0, upper_arm1, forearm0, forearm1, thigh0, thigh1, shin0, shin1;
};

Girths girths(const Subject& s) {
  const double k = s.stature_m / kRefStatureM, b = s.build;
  const bool female = s.sex == Sex::female;
  const double arm = female ? 0.92 : 1.0;
  return {(female ? 0.050 : 0.058) * k + 0.012 * b,
          arm * (0.047 + 0.018 * b) * k,
          arm * (0.037 + 0.010 * b) * k,
          arm * (0.038 + 0.008 * b) * k,
          arm * (0.027 + 0.004 * b) * k,
          (0.080 + 0.030 * b + (female ? 0.008 : 0.0)) * k,
          (0.052 + 0.008 * b) * k,
          (0.050 + 0.008 * b) * k,
          0.033 * k};
}

/// Everything body_solids builds, in order, for one body.
class BodyBuilder {
 public:
  BodyBuilder(const Subject& s, const Kinematics& k)
      : s_(s),
        k_(k),
        fit_(fit_of(s.top)),
        g_(girths(s)),
        scale_(s.stature_m / kRefStatureM),
        head_scale_(s.head_height_m / kRefHeadM),
        torso_len_(k.sk.neck_above_hip_m),
        rib_depth_(s.chest_depth_m - s.bust_m) {
    skin_ = with_texture(s.skin, Texture::plain);
    cloth_ = with_texture(s.top_cloth, Texture::fabric);
    trousers_ = with_texture(s.trousers, Texture::fabric);
  }

  Solids build() {
    head();
    hair();
    torso();
    for (Side side : kSides) arm(side);
    for (Side side : kSides) leg(side);
    if (fit_.drape) drape();
    if (fit_.skirt) skirt();
    if (s_.hijab) hijab();
    if (s_.backpack) backpack();
    return std::move(out_);
  }

 private:
  /// z in the chest / mid frames (origin at the lumbar joint) of torso fraction t
  /// (0 = hip-joint centre, 1 = neck joint).
  double zc(double t) const { return t * torso_len_ - k_.sk.lumbar_above_hip_m; }
  Vector3d hs(double x, double y, double z) const { return head_scale_ * Vector3d(x, y, z); }

  // Torso ellipsoids in the chest frame (skin sizes; cloth is added when emitted).
  Vector3d rib_c() const { return {0.0, 0.05 * rib_depth_, zc(0.62)}; }
  Vector3d rib_semi() const {
    return {0.5 * s_.chest_width_m, 0.5 * rib_depth_, 0.40 * torso_len_};
  }
  Vector3d upper_c() const { return {0.0, 0.03 * rib_depth_, zc(0.84)}; }
  Vector3d upper_semi() const {
    return {0.48 * s_.chest_width_m, 0.44 * rib_depth_, 0.20 * torso_len_};
  }
  double bust_x() const { return 0.27 * s_.chest_width_m; }
  double bust_z() const { return zc(s_.sex == Sex::female ? 0.645 : 0.675); }
  /// Ribcage / upper-chest front or back (dir = +1 / -1) at (x, z), chest frame.
  double chest_surface_y(double x, double z, double dir) const {
    double best = dir > 0 ? -1.0 : 1.0;
    for (const auto& [c, semi] : {std::pair{rib_c(), rib_semi()}, {upper_c(), upper_semi()}}) {
      const double y = ellipsoid_y(c, semi, x, z, dir);
      if (!std::isnan(y)) best = dir > 0 ? std::max(best, y) : std::min(best, y);
    }
    return best;
  }
  double bust_front() const { return chest_surface_y(bust_x(), bust_z(), 1.0) + s_.bust_m; }
  double waist_back() const { return chest_surface_y(0.0, zc(0.62), -1.0) + 0.03 * scale_; }
  /// Back of the shoulder blades: 1.2 cm behind the back at the spine, so a groove runs between.
  double blade_back() const { return chest_surface_y(0.0, zc(0.80), -1.0) - 0.012 * scale_; }
  double pelvis_depth() const { return (0.20 + 0.06 * s_.build) * scale_; }
  double buttock_back() const {
    return -(0.5 * pelvis_depth() + (0.03 + 0.02 * s_.build) * scale_);
  }

  void add(Primitive p) { out_.push_back(std::move(p)); }
  Primitive torso_ellipsoid(const Frame& f, const Vector3d& c, const Vector3d& semi,
                            BodyPart part) const {
    return ellipsoid(f, c, semi + Vector3d::Constant(fit_.torso_m), cloth_, part);
  }

  void head() {
    const Frame& h = k_.head;
    const Vector3d cranium_c = hs(0.0, -0.008, 0.0225);
    const double breadth = s_.sex == Sex::female ? 0.97 : 1.0;
    const Vector3d cranium_semi = hs(0.075 * breadth, 0.096, 0.095);
    const bool hair_texture = s_.hair_style != HairStyle::bald && !s_.hijab;
    Material cranium_m = with_texture(s_.skin, hair_texture ? Texture::hair : Texture::plain);
    cranium_m.colour2_bgr = s_.hair.colour_bgr;
    add(ellipsoid(h, cranium_c, cranium_semi, cranium_m, BodyPart::head));
    Material face_m = with_texture(s_.skin, Texture::face);
    face_m.colour2_bgr = s_.hair.colour_bgr;  // brows and lashes
    // The face is a tall, shallow ellipsoid whose front is nearly a vertical plane from the
    // brows to the chin, so in depth the front of the head is flat with a nose, and the back round.
    add(ellipsoid(h, hs(0.0, 0.035, -0.028), hs(0.062, 0.060, 0.090), face_m, BodyPart::head));
    add(ellipsoid(h, hs(0.0, 0.098, -0.022), hs(0.011, 0.022, 0.026), skin_, BodyPart::nose));
    add(ellipsoid(h, hs(0.0, 0.080, 0.026), hs(0.050, 0.018, 0.020), skin_, BodyPart::face_detail));
    add(ellipsoid(h, hs(0.0, 0.070, -0.098), hs(0.024, 0.020, 0.020), skin_,
                  BodyPart::face_detail));
    const Vector3d neck_base = k_.chest.at(0.0, -0.01 * scale_, zc(1.0) - 0.03 * scale_);
    add(capsule(neck_base, 1.15 * g_.neck, h.at(0.0, -0.015 * head_scale_, -0.075 * head_scale_),
                g_.neck, s_.hijab ? with_texture(s_.scarf, Texture::fabric) : skin_,
                BodyPart::neck));
  }

  void hair() {
    if (s_.hijab || s_.hair_style == HairStyle::bald) return;
    const Frame& h = k_.head;
    const Material m = with_texture(s_.hair, Texture::plain);
    // The cap sits back from the forehead so the face side keeps its skin.
    add(ellipsoid(h, hs(0.0, -0.020, 0.0265), hs(0.081, 0.100, 0.098), m, BodyPart::hair));
    if (s_.hair_style == HairStyle::bun) {
      add(ellipsoid(h, hs(0.0, -0.097, 0.060), Vector3d::Constant(0.040 * scale_), m,
                    BodyPart::hair));
    } else if (s_.hair_style == HairStyle::long_hair) {
      // Hangs from the back of the skull onto the upper back, following both.
      const Vector3d top = h.at(0.0, -0.080 * head_scale_, 0.0);
      const Vector3d bottom = k_.chest.at(0.0, blade_back() - fit_.torso_m, zc(0.78));
      const double half_len = 0.5 * (top - bottom).norm() + 0.03 * scale_;
      add(ellipsoid(0.5 * (top + bottom), frame_between(bottom, top, k_.head.r.col(0)),
                    Vector3d(0.072 * scale_, 0.028 * scale_, half_len), m, BodyPart::hair));
    }
  }

  void torso() {
    const Frame& c = k_.chest;
    const double cw = s_.chest_width_m, sw = s_.shoulder_width_m;
    add(torso_ellipsoid(c, {0.0, -0.02 * rib_depth_, zc(0.95)},
                        {0.5 * sw - 0.012 * scale_, 0.33 * rib_depth_, 0.12 * torso_len_},
                        BodyPart::chest));
    add(torso_ellipsoid(c, upper_c(), upper_semi(), BodyPart::chest));
    add(torso_ellipsoid(c, rib_c(), rib_semi(), BodyPart::chest));
    const double female = s_.sex == Sex::female ? 1.0 : 0.0;
    // Wide and shallow so they blend into the ribcage instead of sitting on it as balls.
    const Vector3d bust_semi(0.23 * cw, 0.045 * scale_ + 0.5 * s_.bust_m,
                             0.21 * cw * (0.85 + 0.15 * female));
    if (s_.top != Top::tight_shirt) {  // looser cloth spans the cleavage
      add(torso_ellipsoid(c, {0.0, bust_front() - bust_semi.y(), bust_z()},
                          {bust_x() + bust_semi.x(), bust_semi.y(), bust_semi.z()},
                          BodyPart::chest));
    }
    for (Side side : kSides) {
      const double sx = lateral_sign(side);
      add(torso_ellipsoid(c, {sx * bust_x(), bust_front() - bust_semi.y(), bust_z()}, bust_semi,
                          BodyPart::chest));
      // The shoulder blades flatten the upper back and leave a shallow groove at the spine.
      const Vector3d blade_semi(0.16 * cw, 0.03 * scale_, 0.17 * torso_len_);
      add(torso_ellipsoid(c, {sx * 0.24 * cw, blade_back() + blade_semi.y(), zc(0.80)}, blade_semi,
                          BodyPart::chest));
    }
    // Waist and belly hang from the mid frame; the lumbar back sits forward of the blades.
    const double bd = s_.belly_depth_m, ww = s_.waist_width_m;
    const double waist_depth = std::min(bd, 0.92 * rib_depth_ + 0.02 * scale_);
    add(torso_ellipsoid(k_.mid, {0.0, waist_back() + 0.5 * waist_depth, zc(0.24)},
                        {0.5 * ww, 0.5 * waist_depth, 0.27 * torso_len_}, BodyPart::abdomen));
    const Vector3d belly_semi(0.42 * ww, 0.30 * bd, 0.22 * torso_len_);
    add(torso_ellipsoid(k_.mid, {0.0, waist_back() + bd - belly_semi.y(), zc(0.17)}, belly_semi,
                        BodyPart::abdomen));
    // Pelvis: its breadth at hip-joint height is hip_width_m.
    const Frame& p = k_.pelvis;
    const double pz = 0.04 * scale_, psz = 0.12 * scale_;
    const double width_at_hip = std::sqrt(1.0 - (pz / psz) * (pz / psz));
    // Below the waist: trousers (a jacket's drape hangs over them where it reaches).
    const Vector3d trousers = Vector3d::Constant(kTrousersM);
    add(ellipsoid(
        p, {0.0, 0.0, pz},
        Vector3d(0.5 * s_.hip_width_m / width_at_hip, 0.5 * pelvis_depth(), psz) + trousers,
        trousers_, BodyPart::pelvis));
    const Vector3d buttock_semi(0.24 * s_.hip_width_m, (0.075 + 0.02 * s_.build) * scale_,
                                0.10 * scale_);
    for (Side side : kSides) {
      add(ellipsoid(p,
                    {lateral_sign(side) * 0.22 * s_.hip_width_m, buttock_back() + buttock_semi.y(),
                     -0.02 * scale_},
                    buttock_semi + trousers, trousers_, BodyPart::pelvis));
    }
  }

  void arm(Side side) {
    const int i = side_index(side);
    const Matrix3d& ua = k_.upper_arm[i];
    const Matrix3d& fa = k_.forearm[i];
    const double s = lateral_sign(side);
    // Long sleeves cover the whole arm; a t-shirt leaves skin below its short sleeve.
    const bool long_sleeves = fit_.long_sleeves;
    const double arm_t = long_sleeves ? fit_.sleeve_m : 0.0;
    const Material& arm_m = long_sleeves ? cloth_ : skin_;
    const double g = 1.0 + 0.25 * s_.build;
    const Vector3d deltoid_c =
        k_.shoulder[i] + ua * Vector3d(s * 0.012 * scale_, 0.0, -0.035 * scale_);
    add(ellipsoid(deltoid_c, ua,
                  Vector3d(0.050 * g, 0.055 * g, 0.075) * scale_ +
                      Vector3d::Constant(std::max(arm_t, 0.5 * fit_.torso_m)),
                  cloth_, sided(BodyPart::left_shoulder, side)));
    add(capsule(k_.shoulder[i], g_.upper_arm0 + arm_t, k_.elbow[i], g_.upper_arm1 + arm_t, arm_m,
                sided(BodyPart::left_upper_arm, side)));
    if (!long_sleeves) {  // short sleeve over the upper half of the upper arm
      const Vector3d end = k_.shoulder[i] + 0.45 * (k_.elbow[i] - k_.shoulder[i]);
      add(capsule(k_.shoulder[i], g_.upper_arm0 + fit_.sleeve_m + 0.002, end,
                  0.5 * (g_.upper_arm0 + g_.upper_arm1) + fit_.sleeve_m, cloth_,
                  sided(BodyPart::left_upper_arm, side)));
    }
    add(capsule(k_.elbow[i], g_.forearm0 + arm_t, k_.wrist[i], g_.forearm1 + arm_t, arm_m,
                sided(BodyPart::left_forearm, side)));
    const double hand_len = k_.sk.hand_m;
    // Relaxed, slightly curled fingers: shorter and thicker than the flat hand.
    add(ellipsoid(k_.wrist[i] - fa.col(2) * (0.42 * hand_len), fa,
                  Vector3d(0.022 * scale_, 0.045 * scale_, 0.45 * hand_len), skin_,
                  sided(BodyPart::left_hand, side)));
  }

  void leg(Side side) {
    const int i = side_index(side);
    const double t = kTrousersM;
    add(capsule(k_.hip[i], g_.thigh0 + t, k_.knee[i], g_.thigh1 + t, trousers_,
                sided(BodyPart::left_thigh, side)));
    add(capsule(k_.knee[i], g_.shin0 + t, k_.ankle[i], g_.shin1 + t, trousers_,
                sided(BodyPart::left_shin, side)));
    const double ha = k_.sk.ankle_height_m, fl = k_.sk.foot_length_m;
    const Vector3d c =
        k_.ankle[i] +
        k_.foot[i] * Vector3d(0.0, 0.5 * fl - k_.sk.heel_behind_ankle_m, -0.5 * ha + 0.008);
    add(ellipsoid(c, k_.foot[i], Vector3d(0.046 * scale_, 0.5 * fl, 0.5 * ha + 0.008),
                  with_texture(s_.shoes, Texture::plain), sided(BodyPart::left_foot, side)));
  }

  /// A jacket's front and back hang straight from the chest to the hem: a tapered stadium-shaped
  /// prism (two round cones and a box between them) in the chest frame. Its top is the ribcage's
  /// cross-section just below the bust, where it hides inside the inflated chest; its hem covers
  /// the hips, hangs from the shoulder blades at the back and from the bust (or, 2 cm less, the
  /// belly) at the front, so a big belly still pushes the cloth out as it does a real jacket.
  void drape() {
    const Frame& c = k_.chest;
    const double t = fit_.torso_m;
    const double top = zc(0.50), hem = zc(0.0) - 0.03 * scale_;
    const Vector3d rc = rib_c(), rs = rib_semi();
    const double across = std::sqrt(std::max(0.0, 1.0 - std::pow((top - rc.z()) / rs.z(), 2)));
    const double top_front = rc.y() + rs.y() * across + t, top_back = rc.y() - rs.y() * across - t;
    const double top_half_width = rs.x() * across + t;
    const double belly_front = waist_back() + s_.belly_depth_m - 0.02 * scale_;
    const double hem_front =
        std::max({chest_surface_y(0.0, bust_z(), 1.0), bust_front(), belly_front}) + t;
    const double hem_back = std::min({blade_back(), buttock_back()}) - t;
    const double hem_half_width =
        std::max({0.5 * s_.chest_width_m, 0.5 * s_.waist_width_m, 0.5 * s_.hip_width_m}) + t;
    const double bt = 0.5 * (top_front - top_back), yt = 0.5 * (top_front + top_back);
    const double bh = 0.5 * (hem_front - hem_back), yh = 0.5 * (hem_front + hem_back);
    const double xt = std::max(top_half_width - bt, 0.01), xh = std::max(hem_half_width - bh, 0.01);
    for (Side side : kSides) {
      const double sx = lateral_sign(side);
      add(capsule(c.at(sx * xt, yt, top), bt, c.at(sx * xh, yh, hem + bh), bh, cloth_,
                  BodyPart::jacket));
    }
    // Fills the shallow valley between the two cones' fronts and backs.
    const double bx = std::min(xt, xh), by = std::min(bt, bh) - 0.01 * scale_;
    add(box(c.at(0.0, 0.5 * (yt + yh), 0.5 * (top + hem)), c.r, Vector3d(bx, by, 0.5 * (top - hem)),
            cloth_, BodyPart::jacket));
  }

  /// A long coat below the hem: a flared round cone from each hip to below the knee and a panel
  /// between them. The cones hang half-way between their own knee and the knees' midpoint, so
  /// the coat follows the legs loosely instead of splitting into trouser legs.
  void skirt() {
    const double t = fit_.torso_m;
    std::array<Vector3d, 2> top{}, bottom{};
    const double r0 = g_.thigh0 + t + 0.005 * scale_, r1 = r0 + 0.012 * scale_;
    for (Side side : kSides) {
      const int i = side_index(side);
      top[i] = k_.hip[i] + k_.body.r.col(2) * (0.04 * scale_);
      const Vector3d knee = 0.5 * k_.knee[i] + 0.25 * (k_.knee[0] + k_.knee[1]);
      bottom[i] = knee - k_.body.r.col(2) * (0.10 * scale_);
      add(capsule(top[i], r0, bottom[i], r1, cloth_, BodyPart::coat_skirt));
    }
    const Matrix3d& r = k_.body.r;
    const Vector3d centre = 0.25 * (top[0] + top[1] + bottom[0] + bottom[1]);
    const double half_x = 0.5 * std::abs((bottom[1] - bottom[0]).dot(r.col(0)));
    const double z_top = 0.5 * (top[0] + top[1]).z();
    const double z_hem = 0.5 * (bottom[0] + bottom[1]).z() - 0.5 * r1;
    Vector3d mid = centre;
    mid.z() = 0.5 * (z_top + z_hem);
    // Nearly flush with the cones' fronts: one flat panel across, not two trouser legs.
    add(box(mid, r, Vector3d(std::max(half_x, 0.02), 0.95 * r0, 0.5 * (z_top - z_hem)), cloth_,
            BodyPart::coat_skirt));
  }

  /// A hood around the skull that leaves the face open, a wrap under the chin around the neck,
  /// a cape over the shoulders and a panel falling onto the upper chest.
  void hijab() {
    const Material m = with_texture(s_.scarf, Texture::fabric);
    const Frame& h = k_.head;
    add(ellipsoid(h, hs(0.0, -0.036, 0.0145), hs(0.095, 0.114, 0.115), m, BodyPart::hijab));
    add(ellipsoid(h, hs(0.0, -0.010, -0.125), hs(0.088, 0.080, 0.080), m, BodyPart::hijab));
    const Frame& c = k_.chest;
    add(ellipsoid(c, {0.0, 0.0, zc(0.95)},
                  {0.5 * s_.shoulder_width_m + 0.02 * scale_, 0.5 * rib_depth_ + 0.03 * scale_,
                   0.09 * scale_},
                  m, BodyPart::hijab));
    const double z = zc(0.78);
    const double front = std::max(chest_surface_y(0.0, z, 1.0), chest_surface_y(0.0, zc(0.84), 1));
    add(ellipsoid(c, {0.0, front + fit_.torso_m - 0.03 * scale_, z},
                  Vector3d(0.14, 0.05, 0.12) * scale_, m, BodyPart::hijab));
  }

  /// Bag on the upper back and a strap over each shoulder.
  void backpack() {
    const Material m = with_texture(s_.bag, Texture::fabric);
    const Frame& c = k_.chest;
    const double back = std::min(blade_back(), chest_surface_y(0.0, zc(0.70), -1.0)) -
                        fit_.torso_m - (fit_.drape ? 0.01 * scale_ : 0.0);
    const Vector3d semi = Vector3d(0.15, 0.085, 0.20) * scale_;
    add(ellipsoid(c, {0.0, back - semi.y() + 0.01 * scale_, zc(0.64)}, semi, m,
                  BodyPart::backpack));
    const double r = 0.012 * scale_;
    const double girdle_half = 0.5 * s_.shoulder_width_m - 0.012 * scale_;
    for (Side side : kSides) {
      const double x = lateral_sign(side) * 0.10 * scale_;
      const double top_z =
          zc(0.95) +
          0.12 * torso_len_ * std::sqrt(std::max(0.0, 1.0 - std::pow(x / girdle_half, 2)));
      const Vector3d over = c.at(x, -0.01 * scale_, top_z + fit_.torso_m + r);
      const Vector3d rear = c.at(0.85 * x, back + 0.005, zc(0.86));
      const Vector3d front =
          c.at(1.1 * x, chest_surface_y(1.1 * x, zc(0.62), 1.0) + fit_.torso_m + r, zc(0.62));
      add(capsule(rear, r, over, r, m, BodyPart::backpack));
      add(capsule(over, r, front, r, m, BodyPart::backpack));
    }
  }

  const Subject& s_;
  const Kinematics& k_;
  Fit fit_;
  Girths g_;
  double scale_, head_scale_, torso_len_, rib_depth_;
  Material skin_, cloth_, trousers_;
  Solids out_;
};

// ---- surface sampling ---------------------------------------------------------------------

/// Points of a surface on a rows x cols grid whose neighbours are neighbours on the surface.
struct Grid {
  int rows = 0, cols = 0;
  bool wrap_cols = false;
  std::vector<Vector3d> p;
  const Vector3d& at(int r, int c) const { return p[static_cast<std::size_t>(r * cols + c)]; }
};

Grid ellipsoid_grid(const Vector3d& c, const Matrix3d& axes, int rows, int cols) {
  Grid g{rows + 1, cols, true, {}};
  for (int r = 0; r <= rows; ++r) {
    const double theta = kPi * r / rows;
    for (int j = 0; j < cols; ++j) {
      const double phi = 2.0 * kPi * j / cols;
      g.p.push_back(c + axes * Vector3d(std::sin(theta) * std::cos(phi),
                                        std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  return g;
}

/// A round cone is the convex hull of its two end spheres; the spheres' grids plus rings along
/// the axis (interpolated radius, inside the hull) give its extent and its cut by a plane.
std::vector<Grid> capsule_grids(const Primitive& p) {
  std::vector<Grid> grids;
  grids.push_back(ellipsoid_grid(p.p0, Matrix3d::Identity() * p.r0, 12, 32));
  grids.push_back(ellipsoid_grid(p.p1, Matrix3d::Identity() * p.r1, 12, 32));
  const Vector3d axis = p.p1 - p.p0;
  if (axis.norm() < 1e-9) return grids;
  const Vector3d a = axis.normalized();
  const Vector3d u = a.unitOrthogonal(), v = a.cross(u);
  constexpr int kRings = 12, kCols = 32;
  Grid g{kRings + 1, kCols, true, {}};
  for (int r = 0; r <= kRings; ++r) {
    const double f = static_cast<double>(r) / kRings;
    const double radius = p.r0 + f * (p.r1 - p.r0);
    for (int j = 0; j < kCols; ++j) {
      const double phi = 2.0 * kPi * j / kCols;
      g.p.push_back(p.p0 + f * axis + radius * (std::cos(phi) * u + std::sin(phi) * v));
    }
  }
  grids.push_back(std::move(g));
  return grids;
}

std::vector<Grid> box_grids(const Primitive& p) {
  constexpr int kN = 10;
  std::vector<Grid> grids;
  for (int axis = 0; axis < 3; ++axis) {
    const Vector3d n = p.axes.col(axis), e1 = p.axes.col((axis + 1) % 3),
                   e2 = p.axes.col((axis + 2) % 3);
    for (double side : {-1.0, 1.0}) {
      Grid g{kN + 1, kN + 1, false, {}};
      for (int r = 0; r <= kN; ++r) {
        for (int c = 0; c <= kN; ++c) {
          g.p.push_back(p.p0 + side * n + (2.0 * r / kN - 1.0) * e1 + (2.0 * c / kN - 1.0) * e2);
        }
      }
      grids.push_back(std::move(g));
    }
  }
  return grids;
}

/// Appends the grid's points at or above z_min and the points where its edges cross z_min.
void append_clipped(const Grid& g, double z_min, std::vector<Vector3d>& out) {
  auto cross = [&](const Vector3d& a, const Vector3d& b) {
    if ((a.z() >= z_min) != (b.z() >= z_min)) {
      out.push_back(a + (z_min - a.z()) / (b.z() - a.z()) * (b - a));
    }
  };
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const Vector3d& p = g.at(r, c);
      if (p.z() >= z_min) out.push_back(p);
      if (r + 1 < g.rows) cross(p, g.at(r + 1, c));
      if (c + 1 < g.cols) {
        cross(p, g.at(r, c + 1));
      } else if (g.wrap_cols) {
        cross(p, g.at(r, 0));
      }
    }
  }
}

// ---- random subjects ----------------------------------------------------------------------

cv::Vec3b bgr(double b, double g, double r) {
  auto c = [](double v) { return static_cast<unsigned char>(std::clamp(v, 0.0, 255.0)); };
  return {c(b), c(g), c(r)};
}

cv::Vec3b hsv_to_bgr(double hue_deg, double sat, double val) {
  const double c = val * sat, h = std::fmod(hue_deg, 360.0) / 60.0;
  const double x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = val - c;
  const int sector = static_cast<int>(h) % 6;
  const std::array<std::array<double, 3>, 6> rgb = {
      {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}}};
  const auto& v = rgb[static_cast<std::size_t>(sector)];
  return bgr(255.0 * (v[2] + m), 255.0 * (v[1] + m), 255.0 * (v[0] + m));
}

cv::Vec3b scaled(const cv::Vec3b& c, double f) { return bgr(c[0] * f, c[1] * f, c[2] * f); }

/// Draws for one subject; every draw goes through here so the sequence is fixed.
class Draw {
 public:
  explicit Draw(std::mt19937_64& rng) : rng_(rng) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  /// Index drawn with the given (unnormalised) weights.
  template <std::size_t N>
  std::size_t pick(const std::array<double, N>& w) {
    double total = 0.0;
    for (double x : w) total += x;
    double r = uniform(0.0, total);
    for (std::size_t i = 0; i + 1 < N; ++i) {
      if ((r -= w[i]) < 0.0) return i;
    }
    return N - 1;
  }

 private:
  std::mt19937_64& rng_;
};

/// Skin from very light (darkness 0) to very dark (1); darker skin reflects a little less near-IR.
Material random_skin(Draw& d, double darkness) {
  static constexpr std::array<std::array<double, 3>, 6> kTones = {{{196, 214, 245},
                                                                   {160, 190, 232},
                                                                   {130, 165, 215},
                                                                   {100, 135, 185},
                                                                   {70, 100, 150},
                                                                   {45, 65, 105}}};
  const double t = darkness * (kTones.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(t), kTones.size() - 2);
  const double f = t - static_cast<double>(i);
  auto mix = [&](int c) {
    return (1 - f) * kTones[i][c] + f * kTones[i + 1][c] + 6.0 * d.normal();
  };
  // One draw per statement: argument evaluation order is unspecified.
  const double b = mix(0), g = mix(1), r = mix(2);
  Material m;
  m.colour_bgr = bgr(b, g, r);
  m.colour2_bgr = scaled(m.colour_bgr, 0.8);
  m.ir_albedo =
      static_cast<float>(std::clamp(0.66 - 0.2 * darkness + 0.03 * d.normal(), 0.35, 0.8));
  return m;
}

Material random_hair(Draw& d, double skin_darkness) {
  struct Hair {
    std::array<double, 3> bgr;
    double ir;
  };
  static constexpr std::array<Hair, 6> kHair = {{{{20, 22, 25}, 0.25},
                                                 {{25, 40, 60}, 0.30},
                                                 {{40, 70, 110}, 0.38},
                                                 {{110, 170, 210}, 0.50},
                                                 {{40, 75, 150}, 0.42},
                                                 {{150, 150, 155}, 0.50}}};
  const double light = 1.0 - skin_darkness;
  const std::size_t i = d.pick(std::array<double, 6>{0.3 + skin_darkness, 0.3, 0.2 * light + 0.05,
                                                     0.15 * light, 0.05 * light, 0.08});
  const auto& h = kHair[i];
  Material m;
  const double fb = d.uniform(0.85, 1.15), fg = d.uniform(0.85, 1.15), fr = d.uniform(0.85, 1.15);
  m.colour_bgr = bgr(h.bgr[0] * fb, h.bgr[1] * fg, h.bgr[2] * fr);
  m.colour2_bgr = m.colour_bgr;
  m.ir_albedo = static_cast<float>(std::clamp(h.ir + 0.04 * d.normal(), 0.1, 0.7));
  return m;
}

/// A dyed fabric. Near-IR reflectance only loosely follows the visible brightness.
Material random_cloth(Draw& d, double sat_max, double val_lo, double val_hi) {
  const double val = d.uniform(val_lo, val_hi);
  const double hue = d.uniform(0.0, 360.0);
  const double sat = d.uniform(0.05, sat_max);
  Material m;
  m.colour_bgr = hsv_to_bgr(hue, sat, val);
  m.colour2_bgr = scaled(m.colour_bgr, d.uniform(0.6, 0.9));
  m.ir_albedo = static_cast<float>(
      std::clamp(0.5 * d.uniform(0.15, 0.9) + 0.5 * (0.2 + 0.6 * val), 0.08, 0.95));
  m.texture = Texture::fabric;
  return m;
}

Material random_trousers(Draw& d) {
  static constexpr std::array<std::array<double, 3>, 4> kBase = {
      {{130, 80, 40},
       {30, 30, 32},
       {100, 100, 100},
       {110, 160, 180}}};  // denim, black, grey, khaki
  const std::size_t i = d.pick(std::array<double, 5>{0.4, 0.2, 0.15, 0.1, 0.15});
  if (i == kBase.size()) return random_cloth(d, 0.6, 0.1, 0.7);
  Material m;
  const auto& b = kBase[i];
  const double f = d.uniform(0.8, 1.2);
  m.colour_bgr = bgr(b[0] * f, b[1] * f, b[2] * f);
  m.colour2_bgr = scaled(m.colour_bgr, 0.8);
  m.ir_albedo = static_cast<float>(d.uniform(0.25, 0.6));
  m.texture = Texture::fabric;
  return m;
}

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("Subject::") + field + " " + why);
}

void require_range(double v, double lo, double hi, const char* field) {
  require(std::isfinite(v) && v >= lo && v <= hi, field,
          "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
              std::to_string(v));
}

}  // namespace

// ---- public API ---------------------------------------------------------------------------

void Subject::validate() const {
  require_range(stature_m, 1.50, 1.95, "stature_m");
  const double h = stature_m;
  require_range(build, 0.0, 1.0, "build");
  require_range(shoulder_width_m, 0.20 * h, 0.28 * h, "shoulder_width_m");
  require_range(chest_width_m, 0.15 * h, 0.24 * h, "chest_width_m");
  require_range(chest_depth_m, 0.11 * h, 0.20 * h, "chest_depth_m");
  require_range(bust_m, 0.0, std::min(0.09, 0.5 * chest_depth_m), "bust_m");
  require_range(waist_width_m, 0.13 * h, 0.24 * h, "waist_width_m");
  require_range(belly_depth_m, 0.09 * h, 0.22 * h, "belly_depth_m");
  require_range(hip_width_m, 0.16 * h, 0.26 * h, "hip_width_m");
  require_range(arm_length_m, 0.29 * h, 0.37 * h, "arm_length_m");
  require_range(leg_length_ratio, 0.48, 0.57, "leg_length_ratio");
  require_range(head_height_m, 0.19, 0.26, "head_height_m");
  require((1.0 - kNeckHeightRel) * h - head_height_m >= 0.04, "head_height_m",
          "leaves less than 4 cm of neck for this stature");
  for (const auto& [m, name] : {std::pair{&skin, "skin.ir_albedo"},
                                {&hair, "hair.ir_albedo"},
                                {&top_cloth, "top_cloth.ir_albedo"},
                                {&trousers, "trousers.ir_albedo"},
                                {&shoes, "shoes.ir_albedo"},
                                {&scarf, "scarf.ir_albedo"},
                                {&bag, "bag.ir_albedo"}}) {
    require_range(m->ir_albedo, 0.0, 1.0, name);
  }
}

Subject random_subject(std::mt19937_64& rng) {
  Draw d(rng);
  Subject s;
  s.sex = d.chance(0.5) ? Sex::female : Sex::male;
  const bool female = s.sex == Sex::female;
  // Population-like statures, with a uniform share so the range ends are trained on too.
  const double h = d.chance(0.15)
                       ? d.uniform(1.50, 1.95)
                       : (female ? 1.630 + 0.068 * d.normal() : 1.765 + 0.072 * d.normal());
  s.stature_m = std::clamp(h, 1.50, 1.95);
  s.build = std::clamp(0.4 + 0.22 * d.normal(), 0.0, 1.0);
  const double b = s.build;
  auto rel = [&](double male, double fem, double per_build, double sd, double lo, double hi) {
    const double v = (female ? fem : male) + per_build * b + sd * d.normal();
    return std::clamp(v, lo, hi) * s.stature_m;
  };
  s.shoulder_width_m = rel(0.229, 0.219, 0.008, 0.007, 0.205, 0.265);
  s.chest_width_m = rel(0.172, 0.162, 0.030, 0.006, 0.152, 0.225);
  const double rib_depth = rel(0.122, 0.114, 0.035, 0.006, 0.105, 0.165);
  s.bust_m = female ? std::clamp(0.025 + 0.040 * b + 0.012 * d.normal(), 0.012, 0.085)
                    : std::clamp(0.008 + 0.012 * b + 0.004 * d.normal(), 0.0, 0.03);
  s.chest_depth_m = std::clamp(rib_depth + s.bust_m, 0.11 * s.stature_m, 0.20 * s.stature_m);
  s.waist_width_m = rel(0.150, 0.138, 0.045, 0.006, 0.135, 0.235);
  s.belly_depth_m = rel(0.108, 0.102, 0.070, 0.006, 0.092, 0.215);
  s.hip_width_m = rel(0.187, 0.207, 0.030, 0.007, 0.165, 0.255);
  s.arm_length_m = rel(0.332, 0.328, 0.0, 0.009, 0.30, 0.36);
  s.leg_length_ratio = std::clamp((female ? 0.525 : 0.530) + 0.012 * d.normal(), 0.49, 0.56);
  const double head =
      0.225 + 0.06 * (s.stature_m - 1.70) + (female ? 0.0 : 0.005) + 0.007 * d.normal();
  s.head_height_m =
      std::clamp(head, 0.195, std::min(0.255, (1.0 - kNeckHeightRel) * s.stature_m - 0.05));

  s.top = static_cast<Top>(d.pick(std::array<double, 4>{0.25, 0.35, 0.25, 0.15}));
  s.hijab = female && d.chance(0.3);
  s.backpack = d.chance(0.15);
  s.hair_style =
      static_cast<HairStyle>(female ? d.pick(std::array<double, 4>{0.2, 0.5, 0.25, 0.05})
                                    : d.pick(std::array<double, 4>{0.68, 0.1, 0.05, 0.17}));

  const double darkness = d.uniform(0.0, 1.0);
  s.skin = random_skin(d, darkness);
  s.hair = random_hair(d, darkness);
  s.top_cloth = random_cloth(d, 0.9, 0.12, 0.95);
  s.trousers = random_trousers(d);
  static constexpr std::array<std::array<double, 4>, 4> kShoes = {
      {{25, 25, 25, 0.25}, {225, 225, 225, 0.75}, {30, 55, 90, 0.35}, {110, 110, 110, 0.45}}};
  const auto& sh = kShoes[d.pick(std::array<double, 4>{0.4, 0.25, 0.2, 0.15})];
  s.shoes.colour_bgr = bgr(sh[0], sh[1], sh[2]);
  s.shoes.colour2_bgr = scaled(s.shoes.colour_bgr, 0.7);
  s.shoes.ir_albedo = static_cast<float>(sh[3]);
  s.scarf = random_cloth(d, 0.7, 0.1, 0.9);
  s.bag = random_cloth(d, 0.5, 0.08, 0.5);
  return s;
}

Skeleton skeleton(const Subject& s) {
  const double h = s.stature_m, k = h / kRefStatureM;
  Skeleton sk{};
  sk.hip_height_m = s.leg_length_ratio * h;
  sk.hip_half_sep_m = 0.25 * s.hip_width_m;
  sk.neck_above_hip_m = kNeckHeightRel * h - sk.hip_height_m;
  sk.lumbar_above_hip_m = 0.25 * sk.neck_above_hip_m;
  sk.shoulder_half_m = 0.5 * s.shoulder_width_m - 0.035 * k;
  sk.shoulder_below_neck_m = 0.025 * k;
  sk.head_above_neck_m = (1.0 - kNeckHeightRel) * h - 0.5 * s.head_height_m;
  sk.upper_arm_m = 0.56 * s.arm_length_m;
  sk.forearm_m = 0.44 * s.arm_length_m;
  sk.hand_m = 0.108 * h;
  sk.ankle_height_m = 0.039 * h;
  sk.thigh_m = 0.5 * (sk.hip_height_m - sk.ankle_height_m);
  sk.shin_m = sk.thigh_m;
  sk.foot_length_m = 0.152 * h;
  sk.heel_behind_ankle_m = 0.2 * sk.foot_length_m;
  return sk;
}

Pose rest_pose(const Subject& s) {
  const Skeleton sk = skeleton(s);
  const Girths g = girths(s);
  const Fit fit = fit_of(s.top);
  const double cloth = fit.torso_m + (fit.long_sleeves ? fit.sleeve_m : 0.0);
  // Abduct just enough that the forearm clears the hips and the elbow clears the waist.
  const double drop = sk.neck_above_hip_m - sk.shoulder_below_neck_m;
  const double clear_hip = 0.5 * s.hip_width_m + g.forearm0 + cloth + 0.012;
  const double clear_waist = 0.5 * s.waist_width_m + g.upper_arm1 + cloth + 0.01;
  const double abd =
      std::max({rad2deg(std::atan2(clear_hip - sk.shoulder_half_m, drop)),
                rad2deg(std::asin(
                    std::clamp((clear_waist - sk.shoulder_half_m) / sk.upper_arm_m, -1.0, 1.0))),
                4.0});
  Pose p;
  for (Side side : kSides) {
    ArmPose& a = p.arm[side_index(side)];
    a.shoulder_flexion_deg = 3.0;
    a.shoulder_abduction_deg = abd + 2.0;
    a.elbow_flexion_deg = 12.0;
    p.leg[side_index(side)].hip_rotation_deg = -7.0;  // slight toe-out
  }
  return p;
}

bool is_upper_body(int part) {
  switch (static_cast<BodyPart>(part)) {
    case BodyPart::head:
    case BodyPart::nose:
    case BodyPart::face_detail:
    case BodyPart::hair:
    case BodyPart::neck:
    case BodyPart::chest:
    case BodyPart::abdomen:
    case BodyPart::pelvis:
    case BodyPart::left_shoulder:
    case BodyPart::right_shoulder:
    case BodyPart::left_upper_arm:
    case BodyPart::right_upper_arm:
    case BodyPart::jacket:
    case BodyPart::coat_skirt:
    case BodyPart::hijab:
    case BodyPart::backpack:
      return true;
    default:
      return false;
  }
}

Solids body_solids(const Subject& subject, const BodyState& state, int owner) {
  const Kinematics k = kinematics(subject, state);
  Solids solids = BodyBuilder(subject, k).build();
  for (Primitive& p : solids) p.owner = owner;
  return solids;
}

std::array<Vector3d, 14> body_joints(const Subject& subject, const BodyState& state) {
  const Kinematics k = kinematics(subject, state);
  constexpr int l = 0, r = 1;
  return {k.head.o,  k.neck,   k.shoulder[l], k.shoulder[r], k.elbow[l], k.elbow[r], k.hand[l],
          k.hand[r], k.hip[l], k.hip[r],      k.knee[l],     k.knee[r],  k.ankle[l], k.ankle[r]};
}

Vector3d torso_centre(const Subject& subject, const BodyState& state) {
  const Kinematics k = kinematics(subject, state);
  return 0.5 * (k.pelvis.o + 0.5 * (k.shoulder[0] + k.shoulder[1]));
}

Vector2d facing_direction(const Subject& subject, const BodyState& state) {
  const Kinematics k = kinematics(subject, state);
  const Vector2d d = k.chest.r.col(1).head<2>();
  // A chest bent through the horizontal still faces where its pelvis points.
  return d.norm() > 1e-6 ? Vector2d(d.normalized())
                         : Vector2d(k.pelvis.r.col(1).head<2>().normalized());
}

std::vector<Vector3d> upper_body_points(const Subject& subject, const BodyState& state) {
  const Kinematics k = kinematics(subject, state);
  const double z_min = k.pelvis.o.z();
  std::vector<Vector3d> out;
  for (const Primitive& p : BodyBuilder(subject, k).build()) {
    if (!is_upper_body(p.part)) continue;
    switch (p.shape) {
      case Shape::ellipsoid:
        append_clipped(ellipsoid_grid(p.p0, p.axes, 24, 48), z_min, out);
        break;
      case Shape::capsule:
        for (const Grid& g : capsule_grids(p)) append_clipped(g, z_min, out);
        break;
      case Shape::box:
        for (const Grid& g : box_grids(p)) append_clipped(g, z_min, out);
        break;
      case Shape::plane:
        break;
    }
  }
  return out;
}

LegPose solve_leg(const Subject& subject, const BodyState& state, Side side,
                  const Vector3d& ankle_w, const Vector3d& foot_forward_w) {
  const Kinematics k = kinematics(subject, state);
  const int i = side_index(side);
  const double s = lateral_sign(side);
  const double a = k.sk.thigh_m, b = k.sk.shin_m;
  const Vector3d hip = k.hip[i];
  const Vector3d to_ankle = ankle_w - hip;
  const double d = std::clamp(to_ankle.norm(), std::abs(a - b) + 1e-6, a + b - 1e-9);
  const Vector3d u =
      to_ankle.norm() > 1e-9 ? Vector3d(to_ankle.normalized()) : Vector3d(-Vector3d::UnitZ());

  // The knee bends toward the toes: the pole is the foot's horizontal forward direction.
  Vector3d pole(foot_forward_w.x(), foot_forward_w.y(), 0.0);
  if (pole.norm() < 1e-9) pole = k.body.r.col(1);
  Vector3d knee_dir = pole - pole.dot(u) * u;
  if (knee_dir.norm() < 1e-9) knee_dir = k.body.r.col(1) - k.body.r.col(1).dot(u) * u;
  knee_dir.normalize();
  const double hip_angle = std::acos(std::clamp((a * a + d * d - b * b) / (2 * a * d), -1.0, 1.0));
  const Vector3d knee = hip + a * (std::cos(hip_angle) * u + std::sin(hip_angle) * knee_dir);

  Matrix3d thigh;
  thigh.col(2) = (hip - knee).normalized();
  thigh.col(1) = (knee_dir - knee_dir.dot(thigh.col(2)) * thigh.col(2)).normalized();
  thigh.col(0) = thigh.col(1).cross(thigh.col(2));
  // Undo R_B * Ry(alpha) Rx(beta) Rz(gamma) with alpha = -s abd, beta = flex, gamma = s rot.
  const Matrix3d rel = k.body.r.transpose() * thigh;
  const double beta = std::asin(std::clamp(-rel(1, 2), -1.0, 1.0));
  const double alpha = std::atan2(rel(0, 2), rel(2, 2));
  const double gamma = std::atan2(rel(1, 0), rel(1, 1));

  LegPose leg;
  leg.hip_flexion_deg = rad2deg(beta);
  leg.hip_abduction_deg = -s * rad2deg(alpha);
  leg.hip_rotation_deg = s * rad2deg(gamma);
  leg.knee_flexion_deg =
      180.0 - rad2deg(std::acos(std::clamp((a * a + b * b - d * d) / (2 * a * b), -1.0, 1.0)));
  const Matrix3d shin = thigh * rot_x(-leg.knee_flexion_deg);
  const Vector3d f = shin.transpose() * foot_forward_w;
  leg.ankle_flexion_deg = rad2deg(std::atan2(f.z(), f.y()));
  return leg;
}

}  // namespace orient::sim
