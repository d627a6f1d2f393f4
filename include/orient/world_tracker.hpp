#pragma once
// One person's position in a world frame W fixed to the floor (002 section 3.4, Eqs. 15-16 and
// 19, 23-24): a constant-velocity Kalman filter on the torso centre in W, so that a moving
// camera's ego-motion does not enter the person's track, speed or walking direction.
// Also the conversions between the camera's ground frame G and W that the pipeline needs when
// frames carry camera poses T_W_C (docs/formats.md). docs/world-frame.md has the equations.
//
// Hold one WorldTracker per person (per box-tracker track id).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "orient/camera.hpp"

namespace orient {

/// T_W_G = T_W_C T_C_G: the camera's ground frame G (docs/formats.md) in W.
Eigen::Isometry3d world_from_ground(const Eigen::Isometry3d& world_from_camera,
                                    const GroundFrame& ground);

/// The yaw of G's +x axis in W, counter-clockwise from W's +x, degrees in (-180, 180]. An angle
/// measured in G's floor plane (alpha, theta: docs/formats.md) becomes the same kind of angle
/// measured from W's axes by adding it; the world yaw of a person is psi_W = alpha + heading - 90.
/// W's z must be up (REP 103) and G level in W: G's x axis is projected onto W's floor.
double ground_heading_in_world_deg(const Eigen::Isometry3d& world_from_ground);

/// The measurement noise of a person's position, per axis (metres), estimated from a clip of one
/// person's raw positions at a steady frame rate (002: R estimated from the measurements): the
/// second difference p[k+1] - 2 p[k] + p[k-1] of a steadily moving point is pure noise with
/// variance 6 sigma^2. Needs at least 3 positions; throws InvalidParams otherwise.
Eigen::Vector3d estimate_position_noise_m(const std::vector<Eigen::Vector3d>& positions);

struct WorldTrackerParams {
  /// Spectral density of the white acceleration driving the velocity (orient::
  /// constant_velocity_Q), horizontally and vertically, (m/s^2)^2 per second: a walker turning
  /// a corner changes velocity by ~1.4 m/s within ~1 s; the torso's height barely changes.
  double horizontal_acceleration_noise = 2.0;
  double vertical_acceleration_noise = 0.05;
  /// The standard deviation of one measured position, horizontally and vertically, metres
  /// (estimate_position_noise_m on the simulator's walks gives 2-4 cm).
  double horizontal_position_std_m = 0.04;
  double vertical_position_std_m = 0.03;
  /// P0 = initial_variance I on position and velocity when the filter starts (002: 10 I).
  double initial_variance = 10.0;
  /// A measurement farther than this many standard deviations from the prediction (squared
  /// Mahalanobis distance > gate_sigma^2 in 3 dimensions) restarts the filter there: a wrong
  /// association or a jump of the camera pose, not a walk.
  double gate_sigma = 6.0;
  /// Without a measurement for longer than this, the filter restarts at the next one, seconds.
  double max_gap_s = 1.0;
  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// The filter's estimate after one frame, in W.
struct WorldState {
  double timestamp_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< torso centre, metres
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< metres per second
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();  ///< m^2
  bool restarted = false;  ///< this frame's measurement started (or restarted) the filter
};

class WorldTracker {
 public:
  using Params = WorldTrackerParams;
  virtual ~WorldTracker() = default;
  WorldTracker(const WorldTracker&) = delete;
  WorldTracker& operator=(const WorldTracker&) = delete;

  /// Throws InvalidParams naming the field.
  static std::unique_ptr<WorldTracker> create(const WorldTrackerParams& params = {});

  /// One frame at `timestamp_s`: predict to it (Eqs. 23-24), then update with `measured_m`, the
  /// person's torso centre in W from this frame (empty: predict only). Empty until the first
  /// measurement. An earlier timestamp (a new recording) resets the filter first; an equal one
  /// updates without predicting. Throws BadInput for a non-finite timestamp or position.
  virtual std::optional<WorldState> update(double timestamp_s,
                                           const std::optional<Eigen::Vector3d>& measured_m) = 0;
  /// The state after the latest update; empty before the first measurement or after reset().
  virtual std::optional<WorldState> state() const = 0;
  virtual void reset() = 0;

 protected:
  WorldTracker() = default;
};

}  // namespace orient
