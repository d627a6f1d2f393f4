#pragma once
// One person's orientation over time (000 sections 3.2-3.3): the orientation tracker and the
// fusion filter in one Kalman filter. Its state is [alpha, alpha_rate] (degrees, degrees per
// second; alpha per docs/formats.md, wrapped to (-180, 180]); it is predicted with the frame
// interval, updated with the regressor's measurement and, while the person walks forwards, with
// the walking direction theta (000 Eqs. 5-6) as a second measurement of alpha, both in one
// information-form update (000 Eqs. 13-16). docs/orientation-tracking.md has the equations.
//
// Hold one OrientationTracker per person (per box-tracker track id).

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "orient/orientation.hpp"

namespace orient {

/// How the person moves relative to where their chest faces.
enum class MotionState {
  still,              ///< slower than min_speed_mps: theta says nothing
  walking,            ///< theta within forward_gate_deg of the facing: fused as a measurement
  side_stepping,      ///< theta about 90 degrees off the facing: not fused
  walking_backwards,  ///< theta about 180 degrees off the facing: not fused
};

/// "still", "walking", "side_stepping", "walking_backwards".
const char* motion_state_name(MotionState state);

struct OrientationTrackerParams {
  // ---- the filter -------------------------------------------------------------------------
  /// Spectral density of the white angular acceleration driving alpha_rate (constant-velocity
  /// model, orient::constant_velocity_Q), (deg/s)^2 per second: larger follows turns sooner,
  /// smaller smooths more (docs/orientation-tracking.md has the sweep this default comes from).
  double rate_noise = 60000.0;
  /// alpha_rate's standard deviation when the filter starts (or restarts), deg/s.
  double initial_rate_std_deg_s = 60.0;
  /// The regressor's std_deg is used as its measurement noise, but never below this, degrees
  /// (an over-confident regressor must not freeze the state).
  double min_measurement_std_deg = 2.0;

  // ---- gating the regressor ---------------------------------------------------------------
  /// A measurement whose innovation exceeds this many of its standard deviations
  /// (sqrt(H P H^T + R)) is an outlier, e.g. a front/back flip, and is not fused.
  double gate_sigma = 3.0;
  /// ... but a measurement within this of the prediction is never an outlier, degrees: a person
  /// turning at a corner turns faster than the rate model expects, and a flip is ~180 off.
  double accept_within_deg = 90.0;
  /// Recovery from a wrong state (a flip taken for real, a turn faster than the gate): when
  /// recovery_measurements of the latest recovery_window measurements were rejected and agree
  /// with each other (each within recovery_spread_deg of the latest), the filter restarts at the
  /// latest one (a window, not a run: a noisy regressor's occasional reading near the wrong state
  /// is accepted and must not start the count again); after recovery_walking_measurements
  /// consecutive rejected ones within forward_gate_deg of a moving person's walking direction,
  /// sooner. (Not at once: a person walking backwards whose measurement flips for a frame looks
  /// the same as a wrong state of a person walking forwards.)
  int recovery_measurements = 6;
  int recovery_window = 8;
  double recovery_spread_deg = 30.0;
  int recovery_walking_measurements = 2;

  // ---- the walking direction (000 Eqs. 5-6) -----------------------------------------------
  /// The floor speed above which the person moves and theta is defined, m/s; once moving, they
  /// count as moving until the speed falls below min_speed_mps - speed_hysteresis_mps.
  double min_speed_mps = 0.3;
  double speed_hysteresis_mps = 0.05;
  /// Motion state from |theta - alpha| (alpha: the predicted orientation): walking up to
  /// forward_gate_deg, walking backwards from 180 - backward_gate_deg, side-stepping between.
  /// Each boundary moves by angle_hysteresis_deg away from the previous frame's state, so a
  /// person near a boundary does not flicker between states. Degrees.
  double forward_gate_deg = 45.0;
  double backward_gate_deg = 45.0;
  double angle_hysteresis_deg = 10.0;
  /// theta's measurement noise: the chest swings about the path by this much, degrees, and a
  /// floor-velocity error of velocity_std_mps turns theta by velocity_std_mps / speed radians;
  /// the two add in quadrature.
  double walking_direction_std_deg = 10.0;
  double velocity_std_mps = 0.1;
  /// Without a floor velocity from the caller, theta and the speed come from the displacement
  /// (Eqs. 5-6) since the newest earlier position at least this long ago (until there is one,
  /// the oldest), divided by its time: like the 000 document's consecutive frames at 10-12 fps,
  /// whatever the frame rate. Seconds; 0 = always the previous frame.
  double displacement_baseline_s = 0.2;

  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// One person's orientation after one frame (the run output's fields, docs/formats.md).
struct OrientationState {
  double timestamp_s = 0.0;
  /// The tracked and fused alpha, degrees in (-180, 180], and its standard deviation; empty
  /// until the first regressor measurement (or, for a person first seen walking, the first
  /// walking direction, taken as facing forwards).
  std::optional<double> orientation_deg;
  std::optional<double> std_deg;
  double rate_deg_s = 0.0;  ///< alpha_rate, deg/s (0 while empty)
  /// This frame's regressor output (whether fused or rejected), or empty.
  std::optional<double> measured_orientation_deg;
  bool measurement_rejected = false;  ///< the gate kept this frame's measurement out
  bool restarted = false;             ///< the filter restarted at this frame's measurement
  /// theta (docs/formats.md: atan2(v_x, -v_y)), degrees; empty while the person is still.
  std::optional<double> walking_direction_deg;
  double speed_mps = 0.0;  ///< floor speed, m/s
  MotionState motion = MotionState::still;
  bool walking_direction_fused = false;  ///< theta entered this frame's update
};

class OrientationTracker {
 public:
  using Params = OrientationTrackerParams;
  virtual ~OrientationTracker() = default;
  OrientationTracker(const OrientationTracker&) = delete;
  OrientationTracker& operator=(const OrientationTracker&) = delete;

  /// Throws InvalidParams naming the field.
  static std::unique_ptr<OrientationTracker> create(const OrientationTrackerParams& params = {});

  /// One frame at `timestamp_s`: predict to it, then update with `measured` (empty: the
  /// regressor had nothing; predict only, std grows) and, while the person walks forwards, the
  /// walking direction. `floor_position_m` is the person's (x, y) on the floor in G (Track::
  /// position_m), metres; `floor_velocity_mps` its rate (Track::velocity_mps), m/s, or empty to
  /// take the displacement of the positions (Eqs. 5-6). Both must be in a frame fixed to the
  /// floor: a moving camera's ego-motion must be removed first. An equal timestamp updates
  /// without predicting; an earlier one (a new recording) resets the tracker first. Throws
  /// BadInput for a non-finite timestamp, position or velocity, or a measurement with a
  /// non-finite angle or a non-positive or non-finite std_deg.
  virtual OrientationState update(
      double timestamp_s, const std::optional<OrientationEstimate>& measured,
      const Eigen::Vector2d& floor_position_m,
      const std::optional<Eigen::Vector2d>& floor_velocity_mps = std::nullopt) = 0;

  /// The state after the latest update; empty before the first or after reset().
  virtual std::optional<OrientationState> state() const = 0;
  /// Forgets the person's history.
  virtual void reset() = 0;

 protected:
  OrientationTracker() = default;
};

}  // namespace orient
