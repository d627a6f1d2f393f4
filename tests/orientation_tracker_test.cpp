#include "orient/orientation_tracker.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/body.hpp"
#include "orient/sim/motion.hpp"

namespace orient {
namespace {

using Eigen::Vector2d;

constexpr double kDt = 1.0 / 30.0;
const Vector2d kSpot(0.0, 2.5);

OrientationEstimate measured(double alpha_deg, double std_deg = 15.0) {
  return {alpha_deg, std_deg, false};
}

/// The floor velocity of walking along theta (docs/formats.md: theta = atan2(v_x, -v_y)).
Vector2d velocity_along(double theta_deg, double speed_mps) {
  return speed_mps * Vector2d(std::sin(deg2rad(theta_deg)), -std::cos(deg2rad(theta_deg)));
}

/// Feeds `frames` frames of a person standing still at `alpha_deg` with noisy measurements;
/// returns the last state.
OrientationState settle(OrientationTracker& tracker, double alpha_deg, int frames, double t0 = 0.0,
                        std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 10.0);
  OrientationState s;
  for (int k = 0; k < frames; ++k)
    s = tracker.update(t0 + k * kDt, measured(alpha_deg + noise(rng)), kSpot, Vector2d::Zero());
  return s;
}

TEST(OrientationTracker, ConstantAngleConvergesAndStdShrinks) {
  const auto tracker = OrientationTracker::create();
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 15.0);
  const OrientationState first =
      tracker->update(0.0, measured(40.0 + noise(rng)), kSpot, Vector2d::Zero());
  ASSERT_TRUE(first.orientation_deg && first.std_deg);
  EXPECT_NEAR(*first.std_deg, 15.0, 1e-9) << "starts at the first measurement with its std";
  OrientationState s = first;
  double raw_error = 0.0, fused_error = 0.0;
  for (int k = 1; k < 300; ++k) {
    const double z = 40.0 + noise(rng);
    s = tracker->update(k * kDt, measured(z), kSpot, Vector2d::Zero());
    if (k < 30) continue;
    raw_error += abs_diff_deg(z, 40.0);
    fused_error += abs_diff_deg(*s.orientation_deg, 40.0);
  }
  EXPECT_LT(fused_error, 0.6 * raw_error);
  EXPECT_LT(abs_diff_deg(*s.orientation_deg, 40.0), 3.0 * *s.std_deg);
  EXPECT_LT(*s.std_deg, 0.6 * *first.std_deg);
  EXPECT_EQ(s.motion, MotionState::still);
  EXPECT_FALSE(s.walking_direction_deg);
  ASSERT_TRUE(tracker->state());
  EXPECT_EQ(tracker->state()->timestamp_s, s.timestamp_s);
}

TEST(OrientationTracker, TurnThroughPlusMinus180WithoutA360Jump) {
  // Turning at 90 deg/s from 100 through 180 to -100 (counter-clockwise seen from above),
  // measured within +-15 degrees (at most 1.5 of the stated std: no outlier).
  const auto tracker = OrientationTracker::create();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-15.0, 15.0);
  std::optional<double> previous;
  bool crossed = false;
  for (int k = 0; k <= 60; ++k) {
    const double truth = wrap_deg(100.0 + 90.0 * k * kDt);
    const OrientationState s =
        tracker->update(k * kDt, measured(truth + noise(rng), 10.0), kSpot, Vector2d::Zero());
    ASSERT_TRUE(s.orientation_deg);
    EXPECT_GT(*s.orientation_deg, -180.0);
    EXPECT_LE(*s.orientation_deg, 180.0);
    EXPECT_FALSE(s.measurement_rejected) << "frame " << k;
    if (k >= 20) {
      EXPECT_LT(abs_diff_deg(*s.orientation_deg, truth), 15.0) << "frame " << k;
    }
    if (previous) {
      EXPECT_LT(abs_diff_deg(*s.orientation_deg, *previous), 15.0) << "frame " << k;
      crossed = crossed || (*previous > 90.0 && *s.orientation_deg < -90.0);
    }
    previous = s.orientation_deg;
  }
  EXPECT_TRUE(crossed) << "the state wrapped from +180 to -180";
  EXPECT_NEAR(tracker->state()->rate_deg_s, 90.0, 40.0);
}

TEST(OrientationTracker, WalkingForwardsFusesThetaAndLowersTheStd) {
  // Walking to image right (theta = +90) at 1 m/s, facing that way; the regressor reads 20
  // degrees low. Fusing theta pulls the state toward the truth and lowers its std.
  const auto walking = OrientationTracker::create();
  const auto standing = OrientationTracker::create();
  OrientationState w, s;
  for (int k = 0; k < 60; ++k) {
    const Vector2d p = kSpot + Vector2d(k * kDt, 0.0);
    w = walking->update(k * kDt, measured(70.0), p, velocity_along(90.0, 1.0));
    s = standing->update(k * kDt, measured(70.0), kSpot, Vector2d::Zero());
  }
  EXPECT_EQ(w.motion, MotionState::walking);
  EXPECT_TRUE(w.walking_direction_fused);
  ASSERT_TRUE(w.walking_direction_deg);
  EXPECT_NEAR(*w.walking_direction_deg, 90.0, 1e-9);
  EXPECT_NEAR(w.speed_mps, 1.0, 1e-9);
  EXPECT_LT(*w.std_deg, *s.std_deg);
  EXPECT_NEAR(*s.orientation_deg, 70.0, 1.0);
  // theta (std ~11.2) and the measurement (std 15) weigh 1/R each: the state sits at ~83.
  EXPECT_NEAR(*w.orientation_deg, 90.0 - 20.0 * 11.18 * 11.18 / (11.18 * 11.18 + 225.0), 1.5);
  EXPECT_EQ(*w.measured_orientation_deg, 70.0);
}

TEST(OrientationTracker, AtACornerTheChestLeadsTheLaggingWalkingDirection) {
  // Walking along theta = -90; at the corner the chest turns to 0 within half a second while the
  // (filtered) path still points the old way. The state follows the chest, not the path.
  const auto tracker = OrientationTracker::create();
  int k = 0;
  for (; k < 30; ++k)
    tracker->update(k * kDt, measured(-90.0, 5.0), kSpot, velocity_along(-90.0, 1.0));
  OrientationState s;
  for (int j = 1; j <= 15; ++j, ++k)
    s = tracker->update(k * kDt, measured(-90.0 + 6.0 * j, 5.0), kSpot, velocity_along(-90.0, 1.0));
  EXPECT_NE(s.motion, MotionState::walking) << "chest and path disagree by 90 degrees";
  EXPECT_FALSE(s.walking_direction_fused);
  ASSERT_TRUE(s.orientation_deg);
  EXPECT_NEAR(*s.orientation_deg, 0.0, 15.0);
}

TEST(OrientationTracker, ThetaFromConsecutivePositionsWithoutAVelocity) {
  // Eqs. 5-6: walking toward the camera (theta = 0) at 1.2 m/s, positions only.
  const auto tracker = OrientationTracker::create();
  OrientationState s;
  for (int k = 0; k < 20; ++k)
    s = tracker->update(k * kDt, measured(0.0), Vector2d(0.0, 3.0 - 1.2 * k * kDt));
  EXPECT_NEAR(s.speed_mps, 1.2, 1e-6);
  ASSERT_TRUE(s.walking_direction_deg);
  EXPECT_NEAR(*s.walking_direction_deg, 0.0, 1e-6);
  EXPECT_EQ(s.motion, MotionState::walking);

  // Walking away from the camera: theta = 180, not -180 (wrapped to (-180, 180]).
  tracker->reset();
  for (int k = 0; k < 20; ++k)
    s = tracker->update(k * kDt, measured(180.0), Vector2d(0.0, 2.0 + 1.0 * k * kDt));
  EXPECT_NEAR(*s.walking_direction_deg, 180.0, 1e-6);
  EXPECT_EQ(s.motion, MotionState::walking);
  EXPECT_GT(*s.orientation_deg, 170.0) << "state near +180 from either side";
}

TEST(OrientationTracker, DisplacementBaselineAveragesOverItsWindow) {
  // Positions jitter by +-2 cm across a 1 m/s walk; over 0.2 s the jitter moves theta by at
  // most ~10 degrees, frame to frame (Eqs. 5-6 at 30 fps) by ~50.
  OrientationTrackerParams consecutive;
  consecutive.displacement_baseline_s = 0.0;
  double err_window = 0.0, err_consecutive = 0.0;
  const auto a = OrientationTracker::create();
  const auto b = OrientationTracker::create(consecutive);
  for (int k = 0; k < 60; ++k) {
    const Vector2d p(-1.0 + k * kDt, 2.5 + (k % 2 ? 0.02 : -0.02));
    const OrientationState sa = a->update(k * kDt, measured(90.0), p);
    const OrientationState sb = b->update(k * kDt, measured(90.0), p);
    if (k < 10) continue;
    err_window = std::max(err_window, abs_diff_deg(*sa.walking_direction_deg, 90.0));
    err_consecutive = std::max(err_consecutive, abs_diff_deg(*sb.walking_direction_deg, 90.0));
  }
  EXPECT_LT(err_window, 12.0);
  EXPECT_GT(err_consecutive, 40.0);
}

TEST(OrientationTracker, SideSteppingIsDetectedAndThetaNotUsed) {
  for (const double side : {90.0, -90.0}) {
    const auto tracker = OrientationTracker::create();
    settle(*tracker, 10.0, 30);
    OrientationState s;
    for (int k = 30; k < 60; ++k)
      s = tracker->update(k * kDt, measured(10.0), kSpot, velocity_along(10.0 + side, 0.6));
    EXPECT_EQ(s.motion, MotionState::side_stepping) << side;
    EXPECT_FALSE(s.walking_direction_fused);
    ASSERT_TRUE(s.walking_direction_deg);
    EXPECT_NEAR(*s.walking_direction_deg, 10.0 + side, 1e-9);
    EXPECT_NEAR(*s.orientation_deg, 10.0, 3.0) << "not pulled toward theta";
  }
}

TEST(OrientationTracker, WalkingBackwardsIsDetectedAndThetaNotUsed) {
  // Facing the camera at -170 (back to it, a little left) and walking toward it: theta = 10.
  const auto tracker = OrientationTracker::create();
  settle(*tracker, -170.0, 30);
  OrientationState s;
  for (int k = 30; k < 90; ++k)
    s = tracker->update(k * kDt, measured(-170.0), kSpot, velocity_along(10.0, 0.5));
  EXPECT_EQ(s.motion, MotionState::walking_backwards);
  EXPECT_FALSE(s.walking_direction_fused);
  EXPECT_LT(abs_diff_deg(*s.orientation_deg, -170.0), 3.0);
  EXPECT_FALSE(s.restarted);
}

TEST(OrientationTracker, MotionStateBoundariesHaveHysteresis) {
  // Facing 0 (a confident regressor holds the state there) while the walking direction swings:
  // side-stepping starts beyond 45 + 10 degrees, walking resumes below 45 - 10.
  const auto tracker = OrientationTracker::create();
  int k = 0;
  const auto step = [&](double theta_deg) {
    ++k;
    return tracker->update(k * kDt, measured(0.0, 2.0), kSpot, velocity_along(theta_deg, 0.8))
        .motion;
  };
  step(0.0);
  EXPECT_EQ(step(30.0), MotionState::walking);
  EXPECT_EQ(step(50.0), MotionState::walking);
  EXPECT_EQ(step(-48.0), MotionState::walking);
  EXPECT_EQ(step(60.0), MotionState::side_stepping);
  EXPECT_EQ(step(40.0), MotionState::side_stepping);
  EXPECT_EQ(step(130.0), MotionState::side_stepping);
  EXPECT_EQ(step(-150.0), MotionState::walking_backwards);
  EXPECT_EQ(step(128.0), MotionState::walking_backwards);
  EXPECT_EQ(step(120.0), MotionState::side_stepping);
  EXPECT_EQ(step(30.0), MotionState::walking);
}

TEST(OrientationTracker, SlowMotionBelowTheSpeedThresholdIsNotUsed) {
  const auto tracker = OrientationTracker::create();
  settle(*tracker, 60.0, 30);
  const OrientationState s =
      tracker->update(30 * kDt, measured(60.0), kSpot, velocity_along(60.0, 0.2));
  EXPECT_EQ(s.motion, MotionState::still);
  EXPECT_FALSE(s.walking_direction_deg);
  EXPECT_FALSE(s.walking_direction_fused);
  EXPECT_NEAR(s.speed_mps, 0.2, 1e-9);
  // Once walking, a dip to 0.27 m/s (within the 0.05 hysteresis) keeps it walking; 0.24 stops.
  tracker->update(31 * kDt, measured(60.0), kSpot, velocity_along(60.0, 0.5));
  EXPECT_EQ(tracker->update(32 * kDt, measured(60.0), kSpot, velocity_along(60.0, 0.27)).motion,
            MotionState::walking);
  EXPECT_EQ(tracker->update(33 * kDt, measured(60.0), kSpot, velocity_along(60.0, 0.24)).motion,
            MotionState::still);
}

TEST(OrientationTracker, ASingleFlippedMeasurementIsRejected) {
  const auto tracker = OrientationTracker::create();
  const OrientationState before = settle(*tracker, 30.0, 60);
  const OrientationState s = tracker->update(60 * kDt, measured(-150.0), kSpot, Vector2d::Zero());
  EXPECT_TRUE(s.measurement_rejected);
  EXPECT_FALSE(s.restarted);
  EXPECT_EQ(*s.measured_orientation_deg, -150.0);
  EXPECT_LT(abs_diff_deg(*s.orientation_deg, *before.orientation_deg), 3.0) << "a predict, not a yank";
  EXPECT_GT(*s.std_deg, *before.std_deg) << "a rejected measurement is a predict only";
  const OrientationState next = tracker->update(61 * kDt, measured(30.0), kSpot, Vector2d::Zero());
  EXPECT_FALSE(next.measurement_rejected);
  EXPECT_NEAR(*next.orientation_deg, 30.0, 10.0);
}

TEST(OrientationTracker, ASustainedJumpIsAcceptedAfterRecoveryMeasurements) {
  // The regressor first said 30 and now consistently says -150 (the state was a flip, or the
  // person turned faster than the gate follows): the filter restarts after 6 measurements.
  OrientationTrackerParams p;
  const auto tracker = OrientationTracker::create(p);
  settle(*tracker, 30.0, 60);
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 8.0);
  int restarted_at = -1;
  OrientationState s;
  for (int k = 0; k < 30; ++k) {
    s = tracker->update((60 + k) * kDt, measured(-150.0 + noise(rng)), kSpot, Vector2d::Zero());
    if (s.restarted && restarted_at < 0) restarted_at = k;
    if (restarted_at < 0) {
      EXPECT_TRUE(s.measurement_rejected) << k;
    }
  }
  EXPECT_EQ(restarted_at, p.recovery_measurements - 1);
  EXPECT_LT(abs_diff_deg(*s.orientation_deg, -150.0), 12.0);
  EXPECT_FALSE(s.measurement_rejected);
}

TEST(OrientationTracker, AnOccasionalReadingNearAWrongStateDoesNotHoldItThere) {
  // The state is a flip (30) of what the regressor now says (-150), but every fourth reading
  // flips back near the state and is accepted: the rejected ones still fill the window.
  OrientationTrackerParams p;
  const auto tracker = OrientationTracker::create(p);
  settle(*tracker, 30.0, 60);
  int restarted_at = -1;
  OrientationState s;
  for (int k = 0; k < 30 && restarted_at < 0; ++k) {
    s = tracker->update((60 + k) * kDt, measured(k % 4 == 3 ? 35.0 : -150.0), kSpot,
                        Vector2d::Zero());
    if (s.restarted) restarted_at = k;
  }
  ASSERT_GE(restarted_at, 0) << "never recovered";
  EXPECT_LT(restarted_at, p.recovery_window);
  EXPECT_LT(abs_diff_deg(*s.orientation_deg, -150.0), 5.0);
}

TEST(OrientationTracker, ScatteredOutliersNeverRestartIt) {
  // Every third measurement is a flip: they are rejected, never agree long enough to restart.
  const auto tracker = OrientationTracker::create();
  settle(*tracker, 0.0, 30);
  OrientationState s;
  for (int k = 30; k < 150; ++k) {
    s = tracker->update(k * kDt, measured(k % 3 == 0 ? 180.0 : 0.0), kSpot, Vector2d::Zero());
    EXPECT_FALSE(s.restarted) << k;
    EXPECT_EQ(s.measurement_rejected, k % 3 == 0) << k;
  }
  EXPECT_LT(std::abs(*s.orientation_deg), 3.0);
}

TEST(OrientationTracker, TheWalkingDirectionRescuesAFlippedState) {
  // The filter locked onto a flip (180) while the person stood; they walk toward the camera
  // (theta = 0) and the regressor says 0: two agreeing frames restart it, then theta is fused.
  const auto tracker = OrientationTracker::create();
  settle(*tracker, 180.0, 30);
  OrientationState s = tracker->update(30 * kDt, measured(0.0), kSpot, velocity_along(0.0, 1.0));
  EXPECT_TRUE(s.measurement_rejected);
  EXPECT_EQ(s.motion, MotionState::walking_backwards) << "relative to the wrong state";
  s = tracker->update(31 * kDt, measured(0.0), kSpot, velocity_along(0.0, 1.0));
  EXPECT_TRUE(s.restarted);
  EXPECT_EQ(s.motion, MotionState::walking);
  EXPECT_TRUE(s.walking_direction_fused);
  EXPECT_LT(std::abs(*s.orientation_deg), 1.0);
}

TEST(OrientationTracker, MissedMeasurementsGrowTheStd) {
  const auto tracker = OrientationTracker::create();
  OrientationState s = settle(*tracker, -45.0, 60);
  for (int k = 60; k < 75; ++k) {
    const OrientationState next = tracker->update(k * kDt, std::nullopt, kSpot, Vector2d::Zero());
    EXPECT_GT(*next.std_deg, *s.std_deg) << k;
    EXPECT_FALSE(next.measured_orientation_deg);
    EXPECT_FALSE(next.measurement_rejected);
    EXPECT_LT(abs_diff_deg(*next.orientation_deg, -45.0), 3.0 * *next.std_deg);
    s = next;
  }
}

TEST(OrientationTracker, EmptyUntilTheFirstMeasurementOrWalk) {
  const auto tracker = OrientationTracker::create();
  OrientationState s = tracker->update(0.0, std::nullopt, kSpot, Vector2d::Zero());
  EXPECT_FALSE(s.orientation_deg);
  EXPECT_FALSE(s.std_deg);
  EXPECT_EQ(s.motion, MotionState::still);
  // First seen walking (theta = -120) with no measurement: taken as facing forwards.
  s = tracker->update(kDt, std::nullopt, kSpot, velocity_along(-120.0, 1.0));
  ASSERT_TRUE(s.orientation_deg);
  EXPECT_NEAR(*s.orientation_deg, -120.0, 1e-9);
  EXPECT_EQ(s.motion, MotionState::walking);
}

TEST(OrientationTracker, EqualTimestampDoesNotPredictAndEarlierResets) {
  const auto tracker = OrientationTracker::create();
  const OrientationState s = settle(*tracker, 20.0, 30);
  const OrientationState same =
      tracker->update(s.timestamp_s, std::nullopt, kSpot, Vector2d::Zero());
  EXPECT_EQ(*same.std_deg, *s.std_deg);
  EXPECT_EQ(*same.orientation_deg, *s.orientation_deg);
  // An earlier timestamp: a new recording. Its first measurement, however far, starts afresh.
  const OrientationState fresh = tracker->update(0.0, measured(-160.0), kSpot, Vector2d::Zero());
  EXPECT_FALSE(fresh.measurement_rejected);
  EXPECT_NEAR(*fresh.orientation_deg, -160.0, 1e-9);
  EXPECT_NEAR(*fresh.std_deg, 15.0, 1e-9);
}

TEST(OrientationTracker, NonFiniteInputIsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto tracker = OrientationTracker::create();
  EXPECT_THROW(tracker->update(nan, measured(0.0), kSpot), BadInput);
  EXPECT_THROW(tracker->update(inf, measured(0.0), kSpot), BadInput);
  EXPECT_THROW(tracker->update(0.0, measured(nan), kSpot), BadInput);
  EXPECT_THROW(tracker->update(0.0, measured(0.0, nan), kSpot), BadInput);
  EXPECT_THROW(tracker->update(0.0, measured(0.0, 0.0), kSpot), BadInput);
  EXPECT_THROW(tracker->update(0.0, measured(0.0), Vector2d(nan, 1.0)), BadInput);
  EXPECT_THROW(tracker->update(0.0, measured(0.0), kSpot, Vector2d(0.0, inf)), BadInput);
  EXPECT_FALSE(tracker->state()) << "bad input leaves the tracker untouched";
  try {
    tracker->update(nan, std::nullopt, kSpot);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.reason()).find("timestamp"), std::string::npos) << e.what();
  }
}

// A simulated person (orient::sim's walking, side-stepping and backward walks) seen through a
// regressor whose error is mostly a slowly varying bias (std 15 degrees, correlation time 1 s,
// as a regressor's error for a held pose is), 5 degrees of white noise and 3 % front/back
// flips; positions with 3 cm and velocities with 0.1 m/s of noise (the box tracker's).
struct SimRun {
  double raw_maae = 0.0, fused_maae = 0.0;
  std::array<int, 4> motion{};  ///< frames per MotionState while the path is walked (> 0.4 m/s)
  int fused_theta = 0, moving = 0;
  int in(MotionState state) const { return motion[static_cast<int>(state)]; }
};

SimRun simulate(const sim::Behaviour& b, const sim::Subject& subject,
                const OrientationTrackerParams& params, std::uint32_t seed) {
  const auto tracker = OrientationTracker::create(params);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double rho = std::exp(-kDt / 1.0);
  double bias = 0.0;
  SimRun r;
  int frames = 0;
  for (double t = 0.0; t < b.duration_s(); t += kDt) {
    const sim::MotionSample m = b.sample(t);
    const Vector2d d = sim::facing_direction(subject, m.state);
    const double truth = rad2deg(std::atan2(d.x(), -d.y()));  // the camera at G's origin
    bias = rho * bias + std::sqrt(1.0 - rho * rho) * 15.0 * n(rng);
    const double z = wrap_deg(truth + bias + 5.0 * n(rng) + (u(rng) < 0.03 ? 180.0 : 0.0));
    const Vector2d position =
        sim::torso_centre(subject, m.state).head<2>() + 0.03 * Vector2d(n(rng), n(rng));
    const Vector2d velocity = m.velocity_mps + 0.1 * Vector2d(n(rng), n(rng));
    const OrientationState o = tracker->update(t, measured(z), position, velocity);
    if (t < 1.0) continue;  // settling
    ++frames;
    r.raw_maae += abs_diff_deg(z, truth);
    r.fused_maae += abs_diff_deg(*o.orientation_deg, truth);
    if (m.walking && m.velocity_mps.norm() > 0.4) {
      ++r.motion[static_cast<int>(o.motion)];
      ++r.moving;
    }
    r.fused_theta += o.walking_direction_fused ? 1 : 0;
  }
  r.raw_maae /= frames;
  r.fused_maae /= frames;
  return r;
}

class SimulatedWalks : public ::testing::Test {
 protected:
  SimulatedWalks() {
    std::mt19937_64 rng(1);
    subject_ = sim::random_subject(rng);
  }
  std::unique_ptr<sim::Behaviour> walk(const sim::Path& path, sim::WalkMode mode, double speed) {
    sim::WalkParams wp;
    wp.mode = mode;
    wp.speed_mps = speed;
    wp.start_s = 0.5;
    wp.seed = 3;
    return sim::make_walk(subject_, path, wp);
  }
  sim::Subject subject_;
};

TEST_F(SimulatedWalks, TheWalkingDirectionHelpsOnThe000Square) {
  const auto square =
      walk(sim::square_path({0.0, 2.5}, 0.0, 2.0, true, 2), sim::WalkMode::forward, 1.0);
  OrientationTrackerParams no_theta;
  no_theta.min_speed_mps = 100.0;  // never moving: the orientation tracker alone
  double raw = 0.0, fused = 0.0, alone = 0.0;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const SimRun with = simulate(*square, subject_, {}, seed);
    const SimRun without = simulate(*square, subject_, no_theta, seed);
    raw += with.raw_maae / 5.0;
    fused += with.fused_maae / 5.0;
    alone += without.fused_maae / 5.0;
    // The motion state follows the measured chest: the simulated regressor's 3 % flips (and its
    // noise at the corners) read as not walking forwards for those frames.
    EXPECT_GT(with.in(MotionState::walking), 0.92 * with.moving);
  }
  std::printf("000 square, 1 m/s, 5 seeds: MAAE raw %.1f, tracked %.1f, tracked + theta %.1f\n",
              raw, alone, fused);
  EXPECT_LT(alone, 0.8 * raw);
  EXPECT_LT(fused, 0.8 * alone);
}

TEST_F(SimulatedWalks, SideSteppingAndWalkingBackwardsAreRecognised) {
  const auto side =
      walk(sim::straight_path({-1.5, 2.5}, {1.5, 2.5}), sim::WalkMode::side_left, 0.6);
  const auto back = walk(sim::straight_path({0.0, 1.5}, {0.0, 3.5}), sim::WalkMode::backward, 0.6);
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const SimRun s = simulate(*side, subject_, {}, seed);
    const SimRun w = simulate(*back, subject_, {}, seed);
    std::printf(
        "seed %u: side-stepping %d of %d moving frames (theta fused in %d), backwards %d of "
        "%d (theta fused in %d)\n",
        seed, s.in(MotionState::side_stepping), s.moving, s.fused_theta,
        w.in(MotionState::walking_backwards), w.moving, w.fused_theta);
    ASSERT_GT(s.moving, 60);
    ASSERT_GT(w.moving, 60);
    EXPECT_GT(s.in(MotionState::side_stepping), 0.9 * s.moving);
    EXPECT_GT(w.in(MotionState::walking_backwards), 0.9 * w.moving);
    EXPECT_LT(s.fused_theta, 0.05 * s.moving);
    EXPECT_LT(w.fused_theta, 0.05 * w.moving);
  }
}

TEST(OrientationTrackerParams, ValidateNamesTheField) {
  const auto expect_invalid = [](OrientationTrackerParams p, const std::string& field) {
    try {
      OrientationTracker::create(p);
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidParams& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  OrientationTrackerParams p;
  EXPECT_NO_THROW(OrientationTracker::create(p));
  p.rate_noise = 0.0;
  expect_invalid(p, "rate_noise");
  p = {};
  p.gate_sigma = -1.0;
  expect_invalid(p, "gate_sigma");
  p = {};
  p.recovery_measurements = 0;
  expect_invalid(p, "recovery_measurements");
  p = {};
  p.recovery_window = p.recovery_measurements - 1;
  expect_invalid(p, "recovery_window");
  p = {};
  p.speed_hysteresis_mps = p.min_speed_mps;
  expect_invalid(p, "speed_hysteresis_mps");
  p = {};
  p.forward_gate_deg = 130.0;
  expect_invalid(p, "backward_gate_deg");
  p = {};
  p.min_measurement_std_deg = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(p, "min_measurement_std_deg");
  p = {};
  p.displacement_baseline_s = -0.1;
  expect_invalid(p, "displacement_baseline_s");
}

TEST(MotionState, Names) {
  EXPECT_STREQ(motion_state_name(MotionState::still), "still");
  EXPECT_STREQ(motion_state_name(MotionState::walking), "walking");
  EXPECT_STREQ(motion_state_name(MotionState::side_stepping), "side_stepping");
  EXPECT_STREQ(motion_state_name(MotionState::walking_backwards), "walking_backwards");
}

}  // namespace
}  // namespace orient
