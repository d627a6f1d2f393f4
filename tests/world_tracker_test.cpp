#include "orient/world_tracker.hpp"

#include <gtest/gtest.h>

#include <random>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

Eigen::Isometry3d planar(double x, double y, double yaw_deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(deg2rad(yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

TEST(WorldFrame, TheFormatsExamplePoseGivesGEqualToW) {
  // docs/formats.md: a level camera 1.2 m above W's origin looking along W's +y.
  Eigen::Isometry3d w_c = Eigen::Isometry3d::Identity();
  w_c.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  w_c.translation() = Eigen::Vector3d(0, 0, 1.2);
  GroundFrame g;
  g.height_m = 1.2;
  const Eigen::Isometry3d w_g = world_from_ground(w_c, g);
  EXPECT_LT((w_g.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(ground_heading_in_world_deg(w_g), 0.0, 1e-12);
}

TEST(WorldFrame, HeadingIsTheYawOfGsXAxisAndWrapsAt180) {
  EXPECT_NEAR(ground_heading_in_world_deg(planar(1, 2, 30)), 30.0, 1e-9);
  EXPECT_NEAR(ground_heading_in_world_deg(planar(0, 0, -120)), -120.0, 1e-9);
  EXPECT_NEAR(ground_heading_in_world_deg(planar(0, 0, 180)), 180.0, 1e-9);
  EXPECT_NEAR(ground_heading_in_world_deg(planar(0, 0, 190)), -170.0, 1e-9);
  // A pitched camera's G is still level: the heading ignores the pitch.
  GroundFrame g;
  g.pitch_deg = 20.0;
  Eigen::Isometry3d w_c = planar(0, 0, 45) * g.ground_from_camera();
  EXPECT_NEAR(ground_heading_in_world_deg(world_from_ground(w_c, g)), 45.0, 1e-9);
}

TEST(WorldFrame, NoiseEstimateRecoversTheStdOfAStraightWalk) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < 3000; ++k)
    p.emplace_back(1.2 * k / 30.0 + noise(rng), 2.0 + noise(rng), 1.1 + 0.5 * noise(rng));
  const Eigen::Vector3d s = estimate_position_noise_m(p);
  EXPECT_NEAR(s.x(), 0.03, 0.002);
  EXPECT_NEAR(s.y(), 0.03, 0.002);
  EXPECT_NEAR(s.z(), 0.015, 0.001);
  EXPECT_THROW(estimate_position_noise_m({p[0], p[1]}), InvalidParams);
}

TEST(WorldTracker, FollowsAConstantVelocityWalkAndSmoothsTheNoise) {
  const auto f = WorldTracker::create();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.04);
  const Eigen::Vector3d v(0.8, -0.6, 0.0);
  double raw = 0.0, filtered = 0.0, velocity_error = 0.0;
  int n = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = k / 30.0;
    const Eigen::Vector3d truth = Eigen::Vector3d(-1.0, 3.0, 1.15) + v * t;
    const Eigen::Vector3d z = truth + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const std::optional<WorldState> s = f->update(t, z);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->restarted, k == 0);
    if (k < 30) continue;
    raw += (z - truth).head<2>().norm();
    filtered += (s->position_m - truth).head<2>().norm();
    velocity_error += (s->velocity_mps - v).head<2>().norm();
    ++n;
  }
  EXPECT_LT(filtered / n, 0.75 * raw / n) << "the filter takes a third of the noise off or more";
  EXPECT_LT(velocity_error / n, 0.3) << "m/s, of 1 m/s";
}

TEST(WorldTracker, PredictsThroughMissesAndRestartsAfterAJumpOrAGap) {
  WorldTrackerParams p;
  p.max_gap_s = 0.5;
  const auto f = WorldTracker::create(p);
  EXPECT_FALSE(f->update(0.0, std::nullopt)) << "nothing before the first measurement";
  for (int k = 0; k <= 30; ++k) f->update(k / 30.0, Eigen::Vector3d(k / 30.0, 2.0, 1.1));
  const std::optional<WorldState> coasting = f->update(1.2, std::nullopt);
  ASSERT_TRUE(coasting);
  EXPECT_FALSE(coasting->restarted);
  EXPECT_NEAR(coasting->position_m.x(), 1.2, 0.05) << "predicted at about 1 m/s";
  const std::optional<WorldState> jumped = f->update(1.25, Eigen::Vector3d(-2.0, 4.0, 1.1));
  EXPECT_TRUE(jumped->restarted) << "3 m off the prediction is another person, not a walk";
  EXPECT_LT((jumped->position_m - Eigen::Vector3d(-2.0, 4.0, 1.1)).norm(), 0.01);
  const std::optional<WorldState> late = f->update(2.0, Eigen::Vector3d(-1.5, 4.0, 1.1));
  EXPECT_TRUE(late->restarted) << "0.75 s without a measurement exceeds max_gap_s";
}

TEST(WorldTracker, AnEarlierTimestampStartsOverAndBadInputIsRefused) {
  const auto f = WorldTracker::create();
  f->update(5.0, Eigen::Vector3d(1, 2, 1));
  f->update(5.1, Eigen::Vector3d(1.1, 2, 1));
  const std::optional<WorldState> s = f->update(0.0, Eigen::Vector3d(-1, 3, 1));
  EXPECT_TRUE(s->restarted);
  EXPECT_EQ(s->velocity_mps, Eigen::Vector3d::Zero());
  f->reset();
  EXPECT_FALSE(f->state());
  EXPECT_THROW(f->update(std::nan(""), Eigen::Vector3d(1, 2, 1)), BadInput);
  EXPECT_THROW(f->update(1.0, Eigen::Vector3d(1, std::nan(""), 1)), BadInput);
  WorldTrackerParams bad;
  bad.horizontal_position_std_m = 0.0;
  EXPECT_THROW(WorldTracker::create(bad), InvalidParams);
}

}  // namespace
}  // namespace orient
