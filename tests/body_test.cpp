#include "orient/sim/body.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

#include "orient/angles.hpp"
#include "orient/camera.hpp"
#include "orient/error.hpp"
#include "orient/labels.hpp"

namespace orient::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- a tiny reference ray caster: what a renderer sees, independent of the one in src/ -------

double round_cone_sdf(const Vector3d& p, const Primitive& c) {  // exact (Quilez)
  const Vector3d ba = c.p1 - c.p0, pa = p - c.p0;
  const double l2 = ba.dot(ba), rr = c.r0 - c.r1, a2 = l2 - rr * rr, il2 = 1.0 / l2;
  const double y = pa.dot(ba), z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm(), y2 = y * y * l2, z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
  if ((z > 0 ? 1.0 : -1.0) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - c.r1;
  if ((y > 0 ? 1.0 : -1.0) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - c.r0;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - c.r0;
}

bool inside(const Primitive& p, const Vector3d& x) {
  if (p.shape == Shape::capsule) return round_cone_sdf(x, p) <= 1e-9;
  const Vector3d q = p.axes.inverse() * (x - p.p0);
  if (p.shape == Shape::ellipsoid) return q.squaredNorm() <= 1.0 + 1e-9;
  return q.cwiseAbs().maxCoeff() <= 1.0 + 1e-9;
}

/// Distance along the unit ray to the first surface of p (kInf if missed).
double hit(const Primitive& p, const Vector3d& o, const Vector3d& d) {
  if (p.shape == Shape::capsule) {
    double t = 0.0;
    for (int i = 0; i < 400 && t < 20.0; ++i) {
      const double s = round_cone_sdf(o + t * d, p);
      if (s < 1e-6) return t;
      t += s;
    }
    return kInf;
  }
  const Eigen::Matrix3d inv = p.axes.inverse();
  const Vector3d po = inv * (o - p.p0), dd = inv * d;
  if (p.shape == Shape::ellipsoid) {
    const double a = dd.dot(dd), b = 2 * po.dot(dd), c = po.dot(po) - 1, disc = b * b - 4 * a * c;
    if (disc < 0) return kInf;
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    return t > 0 ? t : kInf;
  }
  double t0 = -kInf, t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(dd[i]) < 1e-12) {
      if (std::abs(po[i]) > 1) return kInf;
      continue;
    }
    double a = (-1 - po[i]) / dd[i], b = (1 - po[i]) / dd[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1 && t0 > 0 ? t0 : kInf;
}

/// First hit of the ray over the solids accepted by `keep`.
template <typename Keep>
double cast(const Solids& solids, const Vector3d& o, const Vector3d& d, Keep keep) {
  double best = kInf;
  for (const Primitive& p : solids) {
    if (keep(p)) best = std::min(best, hit(p, o, d.normalized()));
  }
  return best;
}
double cast(const Solids& solids, const Vector3d& o, const Vector3d& d) {
  return cast(solids, o, d, [](const Primitive&) { return true; });
}

double top_z(const Primitive& p) {
  switch (p.shape) {
    case Shape::capsule:
      return std::max(p.p0.z() + p.r0, p.p1.z() + p.r1);
    case Shape::ellipsoid:
      return p.p0.z() + p.axes.row(2).norm();
    case Shape::box:
      return p.p0.z() + p.axes.row(2).cwiseAbs().sum();
    case Shape::plane:
      return kInf;
  }
  return kInf;
}
double bottom_z(const Primitive& p) {
  switch (p.shape) {
    case Shape::capsule:
      return std::min(p.p0.z() - p.r0, p.p1.z() - p.r1);
    case Shape::ellipsoid:
      return p.p0.z() - p.axes.row(2).norm();
    case Shape::box:
      return p.p0.z() - p.axes.row(2).cwiseAbs().sum();
    case Shape::plane:
      return -kInf;
  }
  return -kInf;
}

bool is_part(const Primitive& p, BodyPart part) { return p.part == static_cast<int>(part); }

std::vector<Subject> some_subjects(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Subject> out;
  for (int i = 0; i < n; ++i) out.push_back(random_subject(rng));
  return out;
}

BodyState standing_at(const Subject& s, const Vector2d& xy, double yaw_deg) {
  BodyState st;
  st.floor_xy = xy;
  st.yaw_deg = yaw_deg;
  st.pose = rest_pose(s);
  return st;
}

/// Orientation alpha of a facing direction in G (docs/formats.md).
double alpha_of(const Vector2d& d) { return rad2deg(std::atan2(d.x(), -d.y())); }

// ---- tests ---------------------------------------------------------------------------------

// A person 2.5 m ahead of a camera at the origin (looking along +y), facing it: psi = -90.
TEST(Body, FacingTheCameraTheNoseIsNearerThanTheBackOfTheHead) {
  for (const Subject& s : some_subjects(8, 11)) {
    const BodyState st = standing_at(s, {0.0, 2.5}, -90.0);
    EXPECT_NEAR(alpha_of(facing_direction(s, st)), 0.0, 1e-9);
    const Solids solids = body_solids(s, st, 1);
    const Vector3d head = body_joints(s, st)[0];
    const Vector3d camera(0.0, 0.0, head.z());
    // Nose tip: the ray through the head centre meets the nose first, ~12 cm before the centre.
    const double any = cast(solids, camera, head - camera);
    const double nose = cast(solids, camera, head - camera,
                             [](const Primitive& p) { return is_part(p, BodyPart::nose); });
    EXPECT_NEAR(any, nose, 1e-9) << "the nose is the nearest surface on the line of sight";
    EXPECT_LT(nose, head.y() - 0.10);
    // The back of the head is 9-13 cm behind the centre and round: seen from behind, the ray
    // 5 cm off-centre hits only slightly later than the central one (no nose-like point).
    const Vector3d behind(0.0, 5.0, head.z());
    const double back = 5.0 - cast(solids, behind, head - behind);
    EXPECT_GT(back, head.y() + 0.08);
    EXPECT_LT(back, head.y() + 0.16);
    const double back_off = 5.0 - cast(solids, behind + Vector3d(0.05, 0, 0), head - behind);
    EXPECT_LT(back - back_off, 0.03);
    // Chest: at nipple height the front surface is nearer the camera than the back surface.
    const double z = 0.72 * s.stature_m;
    const double front = cast(solids, {0, 0, z}, {0, 1, 0});
    const double rear = 5.0 - cast(solids, {0, 5, z}, {0, -1, 0});
    EXPECT_LT(front, 2.5 - 0.08);
    EXPECT_GT(rear, 2.5 + 0.06);
    EXPECT_LT(front, rear);
  }
}

TEST(Body, FacingImageRightTheNoseIsAtPlusX) {
  const Subject s;
  const BodyState st = standing_at(s, {0.5, 3.0}, 0.0);  // psi = 0: chest faces +x, alpha = +90
  EXPECT_NEAR(alpha_of(facing_direction(s, st)), 90.0, 1e-9);
  const Solids solids = body_solids(s, st, 1);
  const Vector3d head = body_joints(s, st)[0];
  int noses = 0;
  for (const Primitive& p : solids) {
    if (!is_part(p, BodyPart::nose)) continue;
    ++noses;
    EXPECT_GT(p.p0.x(), head.x() + 0.08);
    EXPECT_NEAR(p.p0.y(), head.y(), 1e-6);
  }
  EXPECT_EQ(noses, 1);
}

// The torso's horizontal cross-section is not a symmetric ellipse: chest (and bust) stand out at
// the front, the back is flatter with shoulder blades and a groove along the spine.
TEST(Body, TorsoCrossSectionIsFrontBackAsymmetric) {
  int front_deeper = 0, grooved = 0;
  const auto subjects = some_subjects(20, 5);
  for (const Subject& s : subjects) {
    const BodyState st = standing_at(s, {0.0, 0.0}, 90.0);  // forward = +y, right = +x
    const Solids solids = body_solids(s, st, 1);
    auto torso = [](const Primitive& p) {
      return is_part(p, BodyPart::chest) || is_part(p, BodyPart::abdomen) ||
             is_part(p, BodyPart::jacket);
    };
    const Vector3d axis = torso_centre(s, st);  // on the body axis
    const double z = 0.72 * s.stature_m;
    const double front_y = 5.0 - cast(solids, {0, 5, z}, {0, -1, 0}, torso);  // seen from ahead
    const double back_y = -5.0 + cast(solids, {0, -5, z}, {0, 1, 0}, torso);  // seen from behind
    if (front_y - axis.y() > axis.y() - back_y + 0.01) ++front_deeper;
    // Spine groove: at shoulder-blade height the back is less deep at the spine than 7 cm out.
    const double zb = 0.76 * s.stature_m, xb = 0.24 * s.chest_width_m;
    const double spine = -5.0 + cast(solids, {0, -5, zb}, {0, 1, 0}, torso);
    const double blade = -5.0 + cast(solids, {xb, -5, zb}, {0, 1, 0}, torso);
    if (s.top != Top::loose_jacket && s.top != Top::long_coat && !s.backpack) {
      if (blade < spine - 0.004) ++grooved;
    } else {
      ++grooved;  // a jacket or bag hides the groove
    }
  }
  EXPECT_GE(front_deeper, 18) << "front of the chest farther from the body axis than the back";
  EXPECT_EQ(grooved, static_cast<int>(subjects.size()));

  // The default subject in detail.
  const Subject s;
  const BodyState st = standing_at(s, {0.0, 0.0}, 90.0);
  const Solids solids = body_solids(s, st, 1);
  const double z = 0.72 * s.stature_m;
  const double front_y = 5.0 - cast(solids, {0, 5, z}, {0, -1, 0});
  const double back_y = -5.0 + cast(solids, {0, -5, z}, {0, 1, 0});
  EXPECT_GT(front_y, 0.12);
  EXPECT_LT(-back_y, front_y - 0.01);
  EXPECT_NEAR(front_y - back_y, s.chest_depth_m, 0.04);
}

TEST(Body, TopOfTheHeadIsTheStature) {
  for (const Subject& s : some_subjects(12, 21)) {
    const BodyState st = standing_at(s, {1.0, 2.0}, 30.0);
    double top = -kInf, everything = -kInf;
    for (const Primitive& p : body_solids(s, st, 1)) {
      everything = std::max(everything, top_z(p));
      if (is_part(p, BodyPart::hair) || is_part(p, BodyPart::hijab)) continue;
      top = std::max(top, top_z(p));
    }
    EXPECT_NEAR(top, s.stature_m, 0.01);
    EXPECT_LT(everything, s.stature_m + 0.06) << "hair and hijab add only a few cm";
  }
}

TEST(Body, JointsLieInsideTheirSegments) {
  const std::array<std::vector<BodyPart>, 14> owners = {{
      {BodyPart::head},
      {BodyPart::neck, BodyPart::chest},
      {BodyPart::left_upper_arm, BodyPart::left_shoulder},
      {BodyPart::right_upper_arm, BodyPart::right_shoulder},
      {BodyPart::left_upper_arm, BodyPart::left_forearm},
      {BodyPart::right_upper_arm, BodyPart::right_forearm},
      {BodyPart::left_hand},
      {BodyPart::right_hand},
      {BodyPart::left_thigh, BodyPart::pelvis},
      {BodyPart::right_thigh, BodyPart::pelvis},
      {BodyPart::left_thigh, BodyPart::left_shin},
      {BodyPart::right_thigh, BodyPart::right_shin},
      {BodyPart::left_shin, BodyPart::left_foot},
      {BodyPart::right_shin, BodyPart::right_foot},
  }};
  for (const Subject& s : some_subjects(6, 3)) {
    BodyState st = standing_at(s, {-0.5, 2.0}, 120.0);
    st.pose.arm[0] = {60.0, 30.0, 20.0, 90.0};
    st.pose.leg[1] = {25.0, 5.0, 0.0, 40.0, 10.0};
    st.pose.spine_twist_deg = 15.0;
    st.pose.neck_pitch_deg = 20.0;
    const Solids solids = body_solids(s, st, 1);
    const auto joints = body_joints(s, st);
    for (std::size_t j = 0; j < joints.size(); ++j) {
      bool in = false;
      for (const Primitive& p : solids) {
        for (BodyPart part : owners[j]) in = in || (is_part(p, part) && inside(p, joints[j]));
      }
      EXPECT_TRUE(in) << kJointNames[j] << " outside its segment";
    }
    // The elbow ends the upper arm's capsule axis; the forearm's starts there.
    for (BodyPart part : {BodyPart::left_upper_arm, BodyPart::left_forearm}) {
      EXPECT_TRUE(std::any_of(solids.begin(), solids.end(), [&](const Primitive& p) {
        return is_part(p, part) && p.shape == Shape::capsule &&
               std::min((p.p0 - joints[4]).norm(), (p.p1 - joints[4]).norm()) < 1e-9;
      }));
    }
  }
}

TEST(Body, FeetOnTheFloorWhileStanding) {
  for (const Subject& s : some_subjects(8, 9)) {
    const BodyState st = standing_at(s, {0.0, 3.0}, -45.0);
    const auto joints = body_joints(s, st);
    for (int foot : {12, 13}) {
      EXPECT_GT(joints[static_cast<std::size_t>(foot)].z(), 0.0);
      EXPECT_LT(joints[static_cast<std::size_t>(foot)].z(), 0.1);
    }
    double lowest = kInf;
    for (const Primitive& p : body_solids(s, st, 1)) lowest = std::min(lowest, bottom_z(p));
    EXPECT_NEAR(lowest, 0.0, 0.01) << "soles touch the floor";
  }
}

TEST(Body, UpperBodyPointsSpanHeadTopToHipLevel) {
  for (const Subject& s : some_subjects(10, 17)) {
    const BodyState st = standing_at(s, {0.3, 2.0}, -90.0);
    const auto pts = upper_body_points(s, st);
    ASSERT_GT(pts.size(), 5000u);
    double lo = kInf, hi = -kInf;
    for (const Vector3d& p : pts) {
      lo = std::min(lo, p.z());
      hi = std::max(hi, p.z());
    }
    const double hip_z = body_joints(s, st)[8].z();
    EXPECT_NEAR(lo, hip_z, 1e-6) << "clipped at hip-joint level, with the cut included";
    EXPECT_GE(hi, s.stature_m - 0.003);
    EXPECT_LE(hi, s.stature_m + 0.05);
    if (s.hijab) {
      EXPECT_GT(hi, s.stature_m + 0.005) << "the hijab covers the skull";
    }
  }
}

/// Independent reference: the same solids cut into fine horizontal slices from the clip plane
/// up. A slice of an ellipsoid is exact (a circle in its unit-sphere space), so the cut at hip
/// level is exact too; round cones are the hull of their end spheres plus their lateral rings.
std::vector<Vector3d> dense_upper_body(const Solids& solids, double z_min) {
  std::vector<Vector3d> out;
  constexpr int kSlices = 200, kAround = 300;
  auto slices = [&](const Vector3d& c, const Eigen::Matrix3d& a) {
    const Vector3d row = a.row(2).transpose();  // z(q) = c.z + row . q on the unit sphere
    const double reach = row.norm();
    const Vector3d u = row.unitOrthogonal(), v = row.normalized().cross(u);
    const double lo = std::max(z_min, c.z() - reach), hi = c.z() + reach;
    for (int k = 0; k <= kSlices && lo <= hi; ++k) {
      const double d = lo + (hi - lo) * k / kSlices - c.z();
      const double rho = std::sqrt(std::max(0.0, 1.0 - d * d / (reach * reach)));
      for (int j = 0; j < kAround; ++j) {
        const double ph = 2 * kPi * j / kAround;
        out.push_back(
            c + a * (row * d / (reach * reach) + rho * (std::cos(ph) * u + std::sin(ph) * v)));
      }
    }
  };
  for (const Primitive& p : solids) {
    if (!is_upper_body(p.part)) continue;
    if (p.shape == Shape::ellipsoid) slices(p.p0, p.axes);
    if (p.shape == Shape::capsule) {
      slices(p.p0, Eigen::Matrix3d::Identity() * p.r0);
      slices(p.p1, Eigen::Matrix3d::Identity() * p.r1);
      const Vector3d a = (p.p1 - p.p0).normalized(), u = a.unitOrthogonal(), v = a.cross(u);
      for (int i = 0; i <= kSlices; ++i) {
        const double f = static_cast<double>(i) / kSlices, r = p.r0 + f * (p.r1 - p.r0);
        for (int j = 0; j < kAround; ++j) {
          const double ph = 2 * kPi * j / kAround;
          const Vector3d q = p.p0 + f * (p.p1 - p.p0) + r * (std::cos(ph) * u + std::sin(ph) * v);
          if (q.z() >= z_min) out.push_back(q);
        }
      }
    }
    if (p.shape == Shape::box) {  // faces are planar: the cut by z_min is exact on the grid lines
      for (int axis = 0; axis < 3; ++axis) {
        for (double sgn : {-1.0, 1.0}) {
          for (int i = 0; i <= 100; ++i) {
            for (int j = 0; j <= 100; ++j) {
              const Vector3d q = p.p0 + sgn * p.axes.col(axis) +
                                 (i / 50.0 - 1) * p.axes.col((axis + 1) % 3) +
                                 (j / 50.0 - 1) * p.axes.col((axis + 2) % 3);
              if (q.z() >= z_min) out.push_back(q);
            }
          }
        }
      }
    }
  }
  return out;
}

TEST(Body, UpperBodyPointsGiveTheBoxToAPixel) {
  const PinholeCamera cam;  // 640x480, f = 525 px
  const GroundFrame ground{1.2, 0.0};
  auto rect = [&](const std::vector<Vector3d>& pts) {
    Eigen::Vector4d r(kInf, kInf, -kInf, -kInf);  // u0 v0 u1 v1
    for (const Vector3d& p : pts) {
      const Eigen::Vector2d uv = cam.project(ground.to_camera(p));
      r = Eigen::Vector4d(std::min(r[0], uv.x()), std::min(r[1], uv.y()), std::max(r[2], uv.x()),
                          std::max(r[3], uv.y()));
    }
    return r;
  };
  const auto subjects = some_subjects(3, 61);
  for (std::size_t k = 0; k < subjects.size(); ++k) {
    const Subject& s = subjects[k];
    BodyState st = standing_at(s, {0.2, 1.5}, -90.0 + 70.0 * static_cast<double>(k));
    st.pose.arm[0] = {30.0, 40.0, 0.0, 60.0};
    const double z_min = body_joints(s, st)[8].z();
    const Eigen::Vector4d fast = rect(upper_body_points(s, st));
    const Eigen::Vector4d fine = rect(dense_upper_body(body_solids(s, st, 1), z_min));
    EXPECT_LT((fast - fine).cwiseAbs().maxCoeff(), 0.5)
        << "subject " << k << ": " << fast.transpose() << " vs " << fine.transpose();
    EXPECT_GT(fine[3] - fine[1], 250.0) << "a person at 1.5 m: the box is tall";
  }
}

TEST(Body, UpperBodyPointsLeaveOutForearmsAndHands) {
  Subject s;
  s.top = Top::tight_shirt;
  BodyState st = standing_at(s, {0.0, 0.0}, 90.0);  // body right = +x
  st.pose.arm[1] = {0.0, 90.0, 0.0, 0.0};           // right arm straight out sideways
  auto max_x = [&](const BodyState& b) {
    double m = -kInf;
    for (const Vector3d& p : upper_body_points(s, b)) m = std::max(m, p.x());
    return m;
  };
  const auto joints = body_joints(s, st);
  const double elbow_x = joints[5].x(), hand_x = joints[7].x();
  const double straight = max_x(st);
  EXPECT_GT(straight, elbow_x) << "the upper arm reaches the elbow";
  EXPECT_LT(straight, elbow_x + 0.06) << "but the forearm does not widen the box";
  EXPECT_GT(hand_x, elbow_x + 0.2);
  // Raising the forearm (hand up) leaves the extent where it was.
  BodyState raised = st;
  raised.pose.arm[1] = {0.0, 90.0, -90.0, 90.0};
  EXPECT_GT(body_joints(s, raised)[7].z(), joints[5].z() + 0.2);
  EXPECT_NEAR(max_x(raised), straight, 0.01);
  // No point lies on a forearm or hand solid only.
  const Solids solids = body_solids(s, st, 1);
  for (const Vector3d& p : upper_body_points(s, st)) {
    if (p.x() < elbow_x + 0.05) continue;
    bool on_upper = false;
    for (const Primitive& q : solids)
      on_upper = on_upper || (is_upper_body(q.part) && inside(q, p));
    EXPECT_TRUE(on_upper);
  }
}

TEST(Body, PrimitivesCarryOwnerPartsAndTheFaceFacesForward) {
  for (const Subject& s : some_subjects(10, 41)) {
    BodyState st = standing_at(s, {1.0, 1.0}, 20.0);
    st.pose.spine_twist_deg = 25.0;
    st.pose.neck_yaw_deg = 10.0;
    const Solids solids = body_solids(s, st, 7);
    EXPECT_GE(solids.size(), 25u);
    EXPECT_LE(solids.size(), 52u);
    const Vector2d facing = facing_direction(s, st);
    EXPECT_NEAR(rad2deg(std::atan2(facing.y(), facing.x())), 45.0, 1e-6) << "pelvis + twist";
    int faces = 0;
    for (const Primitive& p : solids) {
      EXPECT_EQ(p.owner, 7);
      EXPECT_GE(p.part, static_cast<int>(BodyPart::head));
      EXPECT_LE(p.part, static_cast<int>(BodyPart::backpack));
      if (p.material.texture == Texture::face) {
        ++faces;
        const Vector3d fwd = p.axes.col(1).normalized();
        const double head_yaw = rad2deg(std::atan2(fwd.y(), fwd.x()));
        EXPECT_NEAR(head_yaw, 55.0, 1e-6) << "face forward = pelvis + twist + neck yaw";
        EXPECT_GT(p.axes.col(2).normalized().z(), 0.999);
      }
    }
    EXPECT_EQ(faces, 1);
  }
  EXPECT_TRUE(is_upper_body(static_cast<int>(BodyPart::left_upper_arm)));
  EXPECT_TRUE(is_upper_body(static_cast<int>(BodyPart::hijab)));
  EXPECT_FALSE(is_upper_body(static_cast<int>(BodyPart::right_forearm)));
  EXPECT_FALSE(is_upper_body(static_cast<int>(BodyPart::left_hand)));
  EXPECT_FALSE(is_upper_body(static_cast<int>(BodyPart::left_thigh)));
  EXPECT_EQ(sided(BodyPart::left_forearm, Side::right), BodyPart::right_forearm);
}

TEST(Body, ClothesChangeTheSurface) {
  Subject base;
  base.top = Top::tight_shirt;
  const BodyState st = standing_at(base, {0.0, 0.0}, 90.0);
  auto width_at = [&](const Subject& s, double z) {
    const Solids solids = body_solids(s, st, 1);
    return (5.0 - cast(solids, {5, 0, z}, {-1, 0, 0})) +
           (5.0 - cast(solids, {-5, 0, z}, {1, 0, 0}));
  };
  auto depth_at = [&](const Subject& s, double z) {
    const Solids solids = body_solids(s, st, 1);
    return (5.0 - cast(solids, {0, 5, z}, {0, -1, 0})) +
           (5.0 - cast(solids, {0, -5, z}, {0, 1, 0}));
  };
  const double belly_z = 0.60 * base.stature_m;
  Subject tshirt = base, jacket = base, coat = base;
  tshirt.top = Top::tshirt;
  jacket.top = Top::loose_jacket;
  coat.top = Top::long_coat;
  EXPECT_GT(depth_at(tshirt, belly_z), depth_at(base, belly_z) + 0.004);
  EXPECT_GT(depth_at(jacket, belly_z), depth_at(base, belly_z) + 0.04) << "jacket hangs loose";
  EXPECT_GT(width_at(jacket, belly_z), width_at(base, belly_z) + 0.04);
  // A long coat reaches below the knees and bridges the legs.
  const double knee_z = body_joints(base, st)[10].z();
  bool skirt_below_knee = false;
  for (const Primitive& p : body_solids(coat, st, 1)) {
    skirt_below_knee =
        skirt_below_knee || (is_part(p, BodyPart::coat_skirt) && bottom_z(p) < knee_z);
  }
  EXPECT_TRUE(skirt_below_knee);
  const double thigh_z = 0.5 * (knee_z + body_joints(base, st)[8].z());
  EXPECT_EQ(cast(body_solids(base, st, 1), {0, 5, thigh_z - 0.1}, {0, -1, 0}), kInf)
      << "a gap between bare legs";
  EXPECT_LT(cast(body_solids(coat, st, 1), {0, 5, thigh_z - 0.1}, {0, -1, 0}), 5.0);

  // Hijab: scarf over the skull and neck, no hair; the face stays open.
  Subject veiled = base;
  veiled.hijab = true;
  veiled.hair_style = HairStyle::long_hair;
  const Solids v = body_solids(veiled, st, 1);
  EXPECT_TRUE(std::none_of(v.begin(), v.end(),
                           [](const Primitive& p) { return is_part(p, BodyPart::hair); }));
  const Vector3d head = body_joints(veiled, st)[0];
  const auto first_part = [&](const Vector3d& o, const Vector3d& d) {
    double best = kInf;
    int part = 0;
    for (const Primitive& p : v) {
      const double t = hit(p, o, d.normalized());
      if (t < best) best = t, part = p.part;
    }
    return part;
  };
  EXPECT_EQ(first_part(head + Vector3d(0, 0, 1), {0, 0, -1}), static_cast<int>(BodyPart::hijab));
  EXPECT_EQ(first_part(head + Vector3d(0, -1, 0), {0, 1, 0}), static_cast<int>(BodyPart::hijab));
  EXPECT_EQ(first_part(head + Vector3d(0, 1, -0.02), {0, -1, 0}), static_cast<int>(BodyPart::nose));
  const double shoulder_z = body_joints(veiled, st)[2].z() + 0.05;
  EXPECT_EQ(first_part(Vector3d(-0.14, 0, shoulder_z + 1), {0, 0, -1}),
            static_cast<int>(BodyPart::hijab))
      << "the drape lies on the shoulders";

  // Backpack: the back stands out by the bag's depth.
  Subject packed = base;
  packed.backpack = true;
  const double z = 0.70 * base.stature_m;
  const double back_plain = -5.0 + cast(body_solids(base, st, 1), {0, -5, z}, {0, 1, 0});
  const double back_packed = -5.0 + cast(body_solids(packed, st, 1), {0, -5, z}, {0, 1, 0});
  EXPECT_LT(back_packed, back_plain - 0.12);
}

TEST(Body, TorsoCentreIsMidwayBetweenHipsAndShoulders) {
  for (const Subject& s : some_subjects(5, 2)) {
    const BodyState st = standing_at(s, {1.5, -2.0}, 77.0);
    const Vector3d c = torso_centre(s, st);
    const auto j = body_joints(s, st);
    const Vector3d expected = 0.5 * (0.5 * (j[8] + j[9]) + 0.5 * (j[2] + j[3]));
    EXPECT_LT((c - expected).norm(), 1e-9);
    EXPECT_NEAR(c.x(), 1.5, 1e-6);
    EXPECT_NEAR(c.y(), -2.0, 1e-6);
    EXPECT_GT(c.z(), 0.62 * s.stature_m);
    EXPECT_LT(c.z(), 0.72 * s.stature_m);
  }
}

TEST(Body, LegSolverPutsTheAnkleOnTarget) {
  for (const Subject& s : some_subjects(5, 8)) {
    BodyState st = standing_at(s, {0.2, 0.4}, 35.0);
    st.pose.pelvis_height_m = -0.03;
    const Vector2d fwd(std::cos(deg2rad(35.0)), std::sin(deg2rad(35.0)));
    for (const auto& [side, ahead, out, lift, pitch] :
         {std::tuple{Side::left, 0.25, 0.02, 0.10, 10.0},
          {Side::right, -0.3, 0.0, 0.14, -40.0},
          {Side::right, 0.05, 0.12, 0.0, 0.0}}) {
      const Vector3d hip = body_joints(s, st)[8 + static_cast<std::size_t>(side_index(side))];
      const Vector2d right(fwd.y(), -fwd.x());
      const Vector2d xy = hip.head<2>() + ahead * fwd + lateral_sign(side) * out * right;
      const Vector3d target(xy.x(), xy.y(), skeleton(s).ankle_height_m + lift);
      const double p = deg2rad(pitch), yaw = deg2rad(35.0 - lateral_sign(side) * 8.0);
      const Vector3d foot_fwd(std::cos(p) * std::cos(yaw), std::cos(p) * std::sin(yaw),
                              std::sin(p));
      st.pose.leg[side_index(side)] = solve_leg(s, st, side, target, foot_fwd);
      const Vector3d ankle = body_joints(s, st)[12 + static_cast<std::size_t>(side_index(side))];
      EXPECT_LT((ankle - target).norm(), 1e-6);
      EXPECT_GE(st.pose.leg[side_index(side)].knee_flexion_deg, 0.0);
    }
  }
}

TEST(Subject, RandomSubjectsVaryRealistically) {
  std::mt19937_64 rng(2024);
  double lo = kInf, hi = -kInf;
  std::set<int> tops, hair;
  int hijabs = 0, packs = 0, women = 0;
  double sw_sum = 0.0;
  std::vector<double> build, belly;
  double hip_ratio[2] = {0, 0};
  int count[2] = {0, 0};
  for (int i = 0; i < 200; ++i) {
    const Subject s = random_subject(rng);
    EXPECT_NO_THROW(s.validate());
    lo = std::min(lo, s.stature_m);
    hi = std::max(hi, s.stature_m);
    tops.insert(static_cast<int>(s.top));
    if (!s.hijab) hair.insert(static_cast<int>(s.hair_style));
    hijabs += s.hijab;
    packs += s.backpack;
    women += s.sex == Sex::female;
    sw_sum += s.shoulder_width_m / s.stature_m;
    build.push_back(s.build);
    belly.push_back(s.belly_depth_m / s.stature_m);
    const int k = s.sex == Sex::female ? 0 : 1;
    hip_ratio[k] += s.hip_width_m / s.shoulder_width_m;
    ++count[k];
  }
  EXPECT_LT(lo, 1.55);
  EXPECT_GT(hi, 1.90);
  EXPECT_EQ(tops.size(), 4u);
  EXPECT_EQ(hair.size(), 4u);
  EXPECT_GT(hijabs, 5);
  EXPECT_LT(hijabs, 60);
  EXPECT_GT(packs, 10);
  EXPECT_GT(women, 70);
  EXPECT_LT(women, 130);
  EXPECT_GT(sw_sum / 200.0, 0.215);
  EXPECT_LT(sw_sum / 200.0, 0.24);
  EXPECT_GT(hip_ratio[0] / count[0], hip_ratio[1] / count[1] + 0.05) << "women: hips vs shoulders";
  // Heavier builds have deeper bellies.
  const double mb = std::accumulate(build.begin(), build.end(), 0.0) / 200.0;
  const double my = std::accumulate(belly.begin(), belly.end(), 0.0) / 200.0;
  double sxy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < 200; ++i) {
    sxy += (build[i] - mb) * (belly[i] - my);
    sxx += (build[i] - mb) * (build[i] - mb);
    syy += (belly[i] - my) * (belly[i] - my);
  }
  EXPECT_GT(sxy / std::sqrt(sxx * syy), 0.7);
}

TEST(Subject, EveryRandomSubjectIsValid) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 5000; ++i) ASSERT_NO_THROW(random_subject(rng).validate()) << "draw " << i;
}

TEST(Subject, SameSeedSameSubjectAndSolids) {
  std::mt19937_64 a(77), b(77), c(78);
  const Subject sa = random_subject(a), sb = random_subject(b), sc = random_subject(c);
  EXPECT_EQ(sa.stature_m, sb.stature_m);
  EXPECT_EQ(sa.belly_depth_m, sb.belly_depth_m);
  EXPECT_EQ(sa.top_cloth.colour_bgr, sb.top_cloth.colour_bgr);
  EXPECT_NE(sa.stature_m, sc.stature_m);
  const BodyState st = standing_at(sa, {0, 2}, 10);
  const Solids x = body_solids(sa, st, 1), y = body_solids(sb, st, 1);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].p0, y[i].p0);
    EXPECT_EQ(x[i].axes, y[i].axes);
  }
}

TEST(Subject, ValidateNamesTheField) {
  Subject s;
  s.stature_m = 2.3;
  try {
    s.validate();
    FAIL() << "2.3 m accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("stature_m"), std::string::npos);
  }
  s = Subject{};
  s.hip_width_m = 0.1;
  EXPECT_THROW(s.validate(), InvalidParams);
  s = Subject{};
  s.skin.ir_albedo = 1.5f;
  EXPECT_THROW(s.validate(), InvalidParams);
  EXPECT_NO_THROW(Subject{}.validate());
}

}  // namespace
}  // namespace orient::sim
