#include "orient/sim/motion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kFps = 30.0;
constexpr std::size_t kLeftHand = 6, kRightHand = 7, kLeftFoot = 12, kRightFoot = 13;

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double yaw_of(const Vector2d& v) { return rad2deg(std::atan2(v.y(), v.x())); }

/// World yaw of the chest at time t.
double facing_yaw(const Subject& s, const Behaviour& b, double t) {
  return yaw_of(facing_direction(s, b.state(t)));
}

Subject subject(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return random_subject(rng);
}

TEST(Gestures, NamesAndIds) {
  EXPECT_STREQ(gesture_name(0), "neutral");
  EXPECT_STREQ(gesture_name(static_cast<int>(Gesture::arms_up)), "arms_up");
  EXPECT_STREQ(gesture_name(kNumGestures), "hands_on_head");
  std::set<std::string> names;
  for (int id = 0; id <= kNumGestures; ++id) names.insert(gesture_name(id));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kNumGestures + 1));
  EXPECT_THROW(gesture_name(-1), InvalidParams);
  EXPECT_THROW(gesture_name(kNumGestures + 1), InvalidParams);
  StandingParams p;
  p.gesture = 11;
  EXPECT_THROW(make_standing(Subject{}, p), InvalidParams);
}

TEST(Gestures, EachGestureHasItsOwnJointConfiguration) {
  const Subject s = subject(4);
  std::vector<std::array<Vector3d, 14>> joints;
  for (int id = 0; id <= kNumGestures; ++id) {
    StandingParams p;
    p.floor_xy = {0.0, 2.5};
    p.yaw_deg = -90.0;
    p.gesture = id;
    p.seed = 9;
    const auto b = make_standing(s, p);
    EXPECT_EQ(b->gesture(1.0), id);
    joints.push_back(body_joints(s, b->state(1.0)));
  }
  for (std::size_t a = 0; a < joints.size(); ++a) {
    for (std::size_t b = a + 1; b < joints.size(); ++b) {
      double furthest = 0.0;
      for (std::size_t j = 0; j < 14; ++j)
        furthest = std::max(furthest, (joints[a][j] - joints[b][j]).norm());
      EXPECT_GT(furthest, 0.15) << gesture_name(static_cast<int>(a)) << " vs "
                                << gesture_name(static_cast<int>(b));
    }
  }
  // Spot checks of what the names promise (person at y = 2.5 facing -y: their left is +x).
  const auto& head = joints[0][0];
  const double stature = s.stature_m;
  EXPECT_GT(joints[1][kLeftHand].z(), stature) << "arms_up";
  EXPECT_GT(joints[1][kRightHand].z(), stature);
  EXPECT_NEAR(joints[2][kLeftHand].z(), joints[2][2].z(), 0.15)
      << "t_pose: hands at shoulder height";
  EXPECT_GT(joints[4][kLeftHand].z(), stature);
  EXPECT_LT(joints[4][kRightHand].z(), 1.0) << "raise_left_arm keeps the right arm down";
  EXPECT_GT(joints[6][kLeftHand].x(), head.x() + 0.4) << "point_left points to the person's left";
  EXPECT_LT(joints[7][kRightHand].x(), head.x() - 0.4);
  EXPECT_GT(joints[10][kLeftHand].z(), head.z()) << "hands_on_head";
  EXPECT_LT(std::abs(joints[10][kLeftHand].x() - head.x()), 0.15);
  const double hip_z = joints[3][8].z();
  EXPECT_NEAR(joints[3][kLeftHand].z(), hip_z + 0.08, 0.1) << "hands_on_hips";
  EXPECT_LT(joints[8][kLeftHand].y(), 2.5 - 0.08) << "arms_crossed: hands in front of the chest";
  EXPECT_LT(joints[8][kLeftHand].x(), head.x()) << "arms_crossed: left hand on the right side";
  EXPECT_GT(joints[8][kRightHand].x(), head.x());
}

TEST(Gestures, OnlyTheWaveMoves) {
  const Subject s;
  for (int id = 1; id <= kNumGestures; ++id) {
    StandingParams p;
    p.gesture = id;
    p.seed = 3;
    const auto b = make_standing(s, p);
    double travel = 0.0;
    const Vector3d start = body_joints(s, b->state(0.0))[kRightHand];
    for (double t = 0.0; t < 2.0; t += 1.0 / kFps) {
      travel = std::max(travel, (body_joints(s, b->state(t))[kRightHand] - start).norm());
    }
    if (id == static_cast<int>(Gesture::wave)) {
      EXPECT_GT(travel, 0.12);
    } else {
      EXPECT_LT(travel, 0.06) << gesture_name(id) << " is held still";
    }
  }
}

TEST(Standing, SwaysAFewCentimetresWithFeetPlanted) {
  const Subject s = subject(12);
  StandingParams p;
  p.floor_xy = {0.4, 2.0};
  p.yaw_deg = 30.0;
  p.seed = 5;
  const auto b = make_standing(s, p);
  EXPECT_DOUBLE_EQ(b->duration_s(), p.duration_s);
  const auto first = body_joints(s, b->state(0.0));
  double sway = 0.0, foot_move = 0.0;
  const Vector3d c0 = torso_centre(s, b->state(0.0));
  for (double t = 0.0; t < 20.0; t += 0.1) {
    const MotionSample m = b->sample(t);
    EXPECT_FALSE(m.walking);
    EXPECT_EQ(m.velocity_mps, Vector2d::Zero());
    EXPECT_EQ(m.gesture, 0);
    sway = std::max(sway, (torso_centre(s, m.state) - c0).head<2>().norm());
    const auto j = body_joints(s, m.state);
    for (std::size_t f : {kLeftFoot, kRightFoot})
      foot_move = std::max(foot_move, (j[f] - first[f]).norm());
  }
  EXPECT_GT(sway, 0.004);
  EXPECT_LT(sway, 0.05);
  EXPECT_LT(foot_move, 1e-6);
}

TEST(Behaviours, AreDeterministicForASeed) {
  const Subject s = subject(1);
  WalkParams w;
  w.seed = 42;
  const Path path = square_path({0.0, 2.5}, 0.0);
  const auto a = make_walk(s, path, w), b = make_walk(s, path, w);
  w.seed = 43;
  const auto c = make_walk(s, path, w);
  for (double t : {0.0, 1.3, 4.7, 9.9}) {
    const auto ja = body_joints(s, a->state(t)), jb = body_joints(s, b->state(t));
    for (std::size_t j = 0; j < 14; ++j) EXPECT_EQ(ja[j], jb[j]);
  }
  EXPECT_NE(body_joints(s, a->state(4.7))[kLeftHand], body_joints(s, c->state(4.7))[kLeftHand]);
}

class Walking : public ::testing::Test {
 protected:
  void SetUp() override {
    WalkParams w;
    w.speed_mps = 1.2;
    w.seed = 7;
    walk_ = make_walk(s_, straight_path({0.0, 1.0}, {10.0, 1.0}), w);
  }
  /// Samples at 30 fps over [t0, t1).
  template <typename F>
  std::vector<double> series(double t0, double t1, F f) const {
    std::vector<double> out;
    for (double t = t0; t < t1; t += 1.0 / kFps) out.push_back(f(walk_->sample(t)));
    return out;
  }
  Subject s_ = subject(33);
  std::unique_ptr<Behaviour> walk_;
};

TEST_F(Walking, AdvancesAtTheSetSpeed) {
  const double x3 = torso_centre(s_, walk_->state(3.0)).x();
  const double x6 = torso_centre(s_, walk_->state(6.0)).x();
  EXPECT_NEAR((x6 - x3) / 3.0, 1.2, 0.03);
  const MotionSample m = walk_->sample(4.0);
  EXPECT_TRUE(m.walking);
  EXPECT_FALSE(m.gesture.has_value());
  EXPECT_NEAR(m.velocity_mps.x(), 1.2, 1e-6);
  EXPECT_NEAR(m.velocity_mps.y(), 0.0, 1e-6);
  // It starts and stops standing, at the ends of the path.
  EXPECT_FALSE(walk_->walking(-1.0));
  EXPECT_FALSE(walk_->walking(walk_->duration_s() + 0.5));
  EXPECT_NEAR(walk_->state(walk_->duration_s() + 1.0).floor_xy.x(), 10.0, 0.05);
  EXPECT_NEAR(walk_->state(0.0).floor_xy.x(), 0.0, 0.05);
}

TEST_F(Walking, LegsAlternateAndArmsCounterSwing) {
  const auto hip_l =
      series(3, 6, [](const MotionSample& m) { return m.state.pose.leg[0].hip_flexion_deg; });
  const auto hip_r =
      series(3, 6, [](const MotionSample& m) { return m.state.pose.leg[1].hip_flexion_deg; });
  const auto arm_l =
      series(3, 6, [](const MotionSample& m) { return m.state.pose.arm[0].shoulder_flexion_deg; });
  const auto arm_r =
      series(3, 6, [](const MotionSample& m) { return m.state.pose.arm[1].shoulder_flexion_deg; });
  EXPECT_LT(pearson(hip_l, hip_r), -0.6) << "legs in anti-phase";
  EXPECT_GT(pearson(arm_l, hip_r), 0.6) << "left arm forward with the right leg";
  EXPECT_LT(pearson(arm_l, hip_l), -0.6);
  EXPECT_LT(pearson(arm_l, arm_r), -0.9);
  const auto [lo, hi] = std::minmax_element(hip_l.begin(), hip_l.end());
  EXPECT_GT(*hi - *lo, 35.0) << "hip flexion range of normal gait";
  const auto knee =
      series(3, 6, [](const MotionSample& m) { return m.state.pose.leg[0].knee_flexion_deg; });
  EXPECT_GT(*std::max_element(knee.begin(), knee.end()), 45.0) << "swing knee flexion";
  const auto bob = series(3, 6, [](const MotionSample& m) { return m.state.pose.pelvis_height_m; });
  const auto [blo, bhi] = std::minmax_element(bob.begin(), bob.end());
  EXPECT_GT(*bhi - *blo, 0.02);
  EXPECT_LT(*bhi - *blo, 0.07);
}

TEST_F(Walking, FacesAlongThePath) {
  for (double t = 2.0; t < 6.0; t += 0.1) {
    const MotionSample m = walk_->sample(t);
    EXPECT_LT(abs_diff_deg(yaw_of(facing_direction(s_, m.state)), yaw_of(m.velocity_mps)), 8.0);
  }
}

TEST_F(Walking, StanceFeetDoNotSlide) {
  const double flat = skeleton(s_).ankle_height_m + 2e-4;
  int flat_pairs = 0;
  auto prev = body_joints(s_, walk_->state(0.0));
  for (double t = 1.0 / kFps; t < walk_->duration_s() + 1.0; t += 1.0 / kFps) {
    const auto now = body_joints(s_, walk_->state(t));
    for (std::size_t f : {kLeftFoot, kRightFoot}) {
      if (now[f].z() < flat && prev[f].z() < flat) {
        ++flat_pairs;
        EXPECT_LT((now[f] - prev[f]).head<2>().norm(), 1e-3) << "t = " << t;
      }
    }
    prev = now;
  }
  EXPECT_GT(flat_pairs, 100);
}

TEST(PathWalking, SquareTurnsSmoothlyThroughFourHeadings) {
  const Subject s = subject(8);
  WalkParams w;
  w.speed_mps = 1.0;
  const auto b = make_walk(s, square_path({0.0, 2.5}, 0.0, 2.0), w);
  std::vector<double> yaws;
  double min_speed_mid = 10.0;
  for (double t = 0.0; t < b->duration_s(); t += 1.0 / kFps) {
    yaws.push_back(facing_yaw(s, *b, t));
    if (t > 2.0 && t < b->duration_s() - 2.0) {
      min_speed_mid = std::min(min_speed_mid, b->velocity(t).norm());
    }
  }
  for (std::size_t i = 1; i < yaws.size(); ++i) {
    EXPECT_LT(abs_diff_deg(yaws[i], yaws[i - 1]), 15.0) << "frame " << i;
  }
  for (double heading : {0.0, 90.0, 180.0, -90.0}) {
    const auto near = std::count_if(yaws.begin(), yaws.end(),
                                    [&](double y) { return abs_diff_deg(y, heading) < 6.0; });
    EXPECT_GT(near, 20) << "walks a while along " << heading;
  }
  EXPECT_LT(min_speed_mid, 0.8) << "slows down at corners";
  EXPECT_GT(min_speed_mid, 0.2);
  // A corner turn (from within 10 deg of 0 to within 10 deg of 90) takes 0.4-1.2 s.
  double left0 = -1, reached90 = -1;
  for (std::size_t i = 1; i < yaws.size(); ++i) {
    if (left0 < 0 && abs_diff_deg(yaws[i - 1], 0.0) < 10.0 && abs_diff_deg(yaws[i], 0.0) >= 10.0 &&
        i > 30) {
      left0 = static_cast<double>(i);
    }
    if (left0 >= 0 && reached90 < 0 && abs_diff_deg(yaws[i], 90.0) < 10.0)
      reached90 = static_cast<double>(i);
  }
  ASSERT_GT(reached90, 0);
  EXPECT_GT((reached90 - left0) / kFps, 0.3);
  EXPECT_LT((reached90 - left0) / kFps, 1.2);
  // The loop closes where it began.
  EXPECT_LT((b->state(b->duration_s() + 1.0).floor_xy - Vector2d(-1.0, 1.5)).norm(), 0.05);
}

TEST(PathWalking, DiamondHeadingsAreTheDiagonals) {
  const Subject s = subject(9);
  WalkParams w;
  const auto b = make_walk(s, diamond_path({0.0, 2.5}, 0.0), w);
  std::vector<double> yaws;
  for (double t = 0.0; t < b->duration_s(); t += 1.0 / kFps) yaws.push_back(facing_yaw(s, *b, t));
  for (double heading : {45.0, 135.0, -135.0, -45.0}) {
    EXPECT_GT(std::count_if(yaws.begin(), yaws.end(),
                            [&](double y) { return abs_diff_deg(y, heading) < 6.0; }),
              20)
        << heading;
  }
  const Path d = diamond_path({0.0, 2.5}, 0.0, 2.0);
  EXPECT_NEAR(d.waypoints[0].x(), 0.0, 1e-9) << "corners on the heading axis and across it";
  EXPECT_NEAR(d.waypoints[0].y(), 2.5 - std::sqrt(2.0), 1e-9);
}

TEST(PathWalking, SideSteppingFacesAcrossTheMotion) {
  const Subject s = subject(10);
  for (WalkMode mode : {WalkMode::side_left, WalkMode::side_right}) {
    WalkParams w;
    w.speed_mps = 0.5;
    w.mode = mode;
    const auto b = make_walk(s, straight_path({-2.0, 2.5}, {2.0, 2.5}), w);
    const double expected = mode == WalkMode::side_right ? 90.0 : -90.0;
    for (double t = 2.0; t < b->duration_s() - 2.0; t += 0.1) {
      const MotionSample m = b->sample(t);
      ASSERT_TRUE(m.walking);
      EXPECT_NEAR(diff_deg(yaw_of(facing_direction(s, m.state)), yaw_of(m.velocity_mps)), expected,
                  8.0);
      // The feet never cross: the left ankle stays on the body's left of the right ankle.
      const auto j = body_joints(s, m.state);
      const Vector2d right =
          Vector2d(std::sin(deg2rad(m.state.yaw_deg)), -std::cos(deg2rad(m.state.yaw_deg)));
      EXPECT_GT((j[kRightFoot] - j[kLeftFoot]).head<2>().dot(right), 0.08);
    }
    EXPECT_NEAR(torso_centre(s, b->state(b->duration_s() + 1)).x(), 2.0, 0.05);
  }
}

TEST(PathWalking, BackwardsFacesAwayFromTheMotion) {
  const Subject s = subject(11);
  WalkParams w;
  w.speed_mps = 0.5;
  w.mode = WalkMode::backward;
  const auto b = make_walk(s, straight_path({0.0, 1.5}, {0.0, 3.5}), w);
  int checked = 0;
  for (double t = 1.0; t < b->duration_s() - 1.0; t += 0.1, ++checked) {
    const MotionSample m = b->sample(t);
    EXPECT_GT(abs_diff_deg(yaw_of(facing_direction(s, m.state)), yaw_of(m.velocity_mps)), 170.0);
  }
  EXPECT_GT(checked, 20);
}

TEST(PathWalking, RandomWalkStaysInItsArea) {
  std::mt19937_64 rng(5);
  const Vector2d lo(-1.5, 1.5), hi(1.5, 4.0);
  const Path p = random_walk_path(lo, hi, 6, rng);
  ASSERT_EQ(p.waypoints.size(), 7u);
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
    EXPECT_TRUE((p.waypoints[i].array() >= lo.array()).all() &&
                (p.waypoints[i].array() <= hi.array()).all());
    if (i > 0) {
      EXPECT_GE((p.waypoints[i] - p.waypoints[i - 1]).norm(), 1.0 - 1e-9);
    }
  }
  const Subject s = subject(12);
  const auto b = make_walk(s, p, WalkParams{});
  for (double t = 0.0; t < b->duration_s(); t += 0.2) {
    const Vector2d xy = b->state(t).floor_xy;
    EXPECT_TRUE((xy.array() >= lo.array() - 0.1).all() && (xy.array() <= hi.array() + 0.1).all());
  }
}

TEST(Turning, TurnsInPlaceWithSmallSteps) {
  const Subject s = subject(13);
  TurningParams p;
  p.floor_xy = {0.5, 2.0};
  p.start_yaw_deg = -90.0;
  p.turn_deg = 180.0;
  p.rate_deg_s = 90.0;
  const auto b = make_turning(s, p);
  EXPECT_NEAR(b->duration_s(), 2.5, 1e-9);
  double prev = facing_yaw(s, *b, 0.0), max_step = 0.0, drift = 0.0;
  bool stepped = false;
  for (double t = 0.0; t < 4.0; t += 1.0 / kFps) {
    const double y = facing_yaw(s, *b, t);
    max_step = std::max(max_step, abs_diff_deg(y, prev));
    prev = y;
    const MotionSample m = b->sample(t);
    EXPECT_FALSE(m.walking);
    drift = std::max(drift, (m.state.floor_xy - p.floor_xy).norm());
    stepped = stepped || body_joints(s, m.state)[kLeftFoot].z() > skeleton(s).ankle_height_m + 0.02;
  }
  EXPECT_LT(max_step, 15.0);
  EXPECT_LT(drift, 0.05);
  EXPECT_TRUE(stepped) << "the feet step round, not pivot";
  EXPECT_NEAR(abs_diff_deg(facing_yaw(s, *b, 3.5), 90.0), 0.0, 3.0);
  EXPECT_NEAR(abs_diff_deg(facing_yaw(s, *b, 0.2), -90.0), 0.0, 3.0);
  // The feet end beside each other, square to the new heading.
  const auto j = body_joints(s, b->state(4.0));
  const Vector2d across = (j[kRightFoot] - j[kLeftFoot]).head<2>();
  EXPECT_LT(abs_diff_deg(yaw_of(across), 0.0), 12.0)
      << "right foot on the right of a +y facing body";
}

TEST(Params, ValidateNamesTheField) {
  const Subject s;
  WalkParams w;
  w.speed_mps = 2.5;
  try {
    make_walk(s, straight_path({0, 0}, {1, 0}), w);
    FAIL() << "2.5 m/s accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("speed_mps"), std::string::npos);
  }
  EXPECT_THROW(make_walk(s, Path{{{1.0, 1.0}}}, WalkParams{}), InvalidParams);
  EXPECT_THROW(make_walk(s, Path{{{1.0, 1.0}, {1.0, 1.0}}}, WalkParams{}), InvalidParams);
  TurningParams t;
  t.rate_deg_s = 0.0;
  EXPECT_THROW(make_turning(s, t), InvalidParams);
  StandingParams st;
  st.sway_scale = -1.0;
  EXPECT_THROW(make_standing(s, st), InvalidParams);
  EXPECT_THROW(square_path({0, 0}, 0.0, -1.0), InvalidParams);
}

}  // namespace
}  // namespace orient::sim
