#include "orient/orientation_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/kalman.hpp"

namespace orient {

const char* motion_state_name(MotionState state) {
  switch (state) {
    case MotionState::still:
      return "still";
    case MotionState::walking:
      return "walking";
    case MotionState::side_stepping:
      return "side_stepping";
    case MotionState::walking_backwards:
      return "walking_backwards";
  }
  throw InvalidParams("motion_state_name: unknown MotionState");
}

namespace {

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok)
    throw InvalidParams(std::string("OrientationTrackerParams.") + field + " = " +
                        std::to_string(value) + ": " + rule);
}

}  // namespace

void OrientationTrackerParams::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  require(positive(rate_noise), "rate_noise", rate_noise, "must be > 0");
  require(positive(initial_rate_std_deg_s), "initial_rate_std_deg_s", initial_rate_std_deg_s,
          "must be > 0");
  require(positive(min_measurement_std_deg), "min_measurement_std_deg", min_measurement_std_deg,
          "must be > 0");
  require(positive(gate_sigma), "gate_sigma", gate_sigma, "must be > 0");
  require(std::isfinite(accept_within_deg) && accept_within_deg >= 0.0 && accept_within_deg < 180.0,
          "accept_within_deg", accept_within_deg, "must be in [0, 180)");
  require(recovery_measurements >= 1, "recovery_measurements", recovery_measurements,
          "must be >= 1");
  require(recovery_window >= recovery_measurements, "recovery_window", recovery_window,
          "must be >= recovery_measurements");
  require(recovery_walking_measurements >= 1, "recovery_walking_measurements",
          recovery_walking_measurements, "must be >= 1");
  require(non_negative(recovery_spread_deg) && recovery_spread_deg <= 180.0, "recovery_spread_deg",
          recovery_spread_deg, "must be in [0, 180]");
  require(positive(min_speed_mps), "min_speed_mps", min_speed_mps, "must be > 0");
  require(non_negative(speed_hysteresis_mps) && speed_hysteresis_mps < min_speed_mps,
          "speed_hysteresis_mps", speed_hysteresis_mps, "must be in [0, min_speed_mps)");
  require(non_negative(angle_hysteresis_deg), "angle_hysteresis_deg", angle_hysteresis_deg,
          "must be >= 0");
  require(std::isfinite(forward_gate_deg) && forward_gate_deg > angle_hysteresis_deg,
          "forward_gate_deg", forward_gate_deg, "must be > angle_hysteresis_deg");
  require(std::isfinite(backward_gate_deg) && backward_gate_deg > angle_hysteresis_deg,
          "backward_gate_deg", backward_gate_deg, "must be > angle_hysteresis_deg");
  // The side-stepping band must stay open whichever way the hysteresis shifts its edges.
  require(forward_gate_deg + backward_gate_deg + 2.0 * angle_hysteresis_deg < 180.0,
          "backward_gate_deg", backward_gate_deg,
          "forward_gate_deg + backward_gate_deg + 2 angle_hysteresis_deg must be < 180");
  require(positive(walking_direction_std_deg), "walking_direction_std_deg",
          walking_direction_std_deg, "must be > 0");
  require(non_negative(velocity_std_mps), "velocity_std_mps", velocity_std_mps, "must be >= 0");
  require(non_negative(displacement_baseline_s), "displacement_baseline_s", displacement_baseline_s,
          "must be >= 0");
}

namespace {

constexpr const char* kSource = "orientation tracker";

/// One scalar measurement of alpha (state 0), angular.
Measurement alpha_measurement(double z_deg, double std_deg) {
  Measurement m;
  m.z = Eigen::VectorXd::Constant(1, z_deg);
  m.H = Eigen::MatrixXd::Zero(1, 2);
  m.H(0, 0) = 1.0;
  m.R = Eigen::MatrixXd::Constant(1, 1, std_deg * std_deg);
  m.angular_rows = {0};
  return m;
}

class OrientationTrackerImpl final : public OrientationTracker {
 public:
  explicit OrientationTrackerImpl(const OrientationTrackerParams& p) : p_(p) {}

  OrientationState update(double t, const std::optional<OrientationEstimate>& measured,
                          const Eigen::Vector2d& position,
                          const std::optional<Eigen::Vector2d>& velocity) override {
    check_input(t, measured, position, velocity);
    if (last_ && t < last_->timestamp_s) reset();
    const double dt = last_ ? t - last_->timestamp_s : 0.0;
    if (kf_ && dt > 0.0) {
      kf_->predict(constant_velocity_F(1, dt),
                   constant_velocity_Q(Eigen::VectorXd::Constant(1, p_.rate_noise), dt));
    }

    OrientationState out;
    out.timestamp_s = t;
    const Eigen::Vector2d v = floor_velocity(t, position, velocity);
    out.speed_mps = v.norm();
    const bool was_moving = last_ && last_->motion != MotionState::still;
    const bool moving =
        out.speed_mps >= p_.min_speed_mps - (was_moving ? p_.speed_hysteresis_mps : 0.0);
    std::optional<Measurement> walk;
    if (moving) {
      // theta = atan2(v_x, -v_y) (docs/formats.md); Eq. 6 in the orientation's convention.
      const double theta = rad2deg(std::atan2(v.x(), -v.y()));
      out.walking_direction_deg = wrap_deg(theta);
      const double velocity_std_deg = rad2deg(p_.velocity_std_mps / out.speed_mps);
      walk = alpha_measurement(*out.walking_direction_deg,
                               std::hypot(p_.walking_direction_std_deg, velocity_std_deg));
    }

    std::optional<Measurement> meas;
    if (measured) {
      out.measured_orientation_deg = wrap_deg(measured->orientation_deg);
      meas = alpha_measurement(*out.measured_orientation_deg,
                               std::max(measured->std_deg, p_.min_measurement_std_deg));
    }

    if (kf_ && meas && kf_->mahalanobis2(*meas) > p_.gate_sigma * p_.gate_sigma &&
        abs_diff_deg(*out.measured_orientation_deg, kf_->state()(0)) > p_.accept_within_deg) {
      out.restarted = reject(*out.measured_orientation_deg, out.walking_direction_deg);
      out.measurement_rejected = !out.restarted;
      if (out.restarted) start(*meas);
      meas.reset();  // an outlier, or the new state (fusing it again would count it twice)
    } else if (meas) {
      accept(*out.measured_orientation_deg);
      if (!kf_) {
        start(*meas);
        meas.reset();
      }
    }
    if (!kf_ && walk) {
      start(*walk);  // first seen walking: people walk forwards far more often than not
      walk.reset();
    }

    if (kf_) {
      // The body's own measurement, when fused, says best where the chest points: at a corner
      // the chest turns before the path does, and the lagging walking direction must not hold
      // the state back.
      const double facing = meas ? *out.measured_orientation_deg : kf_->state()(0);
      out.motion = moving ? classify(abs_diff_deg(*out.walking_direction_deg, facing))
                          : MotionState::still;
      std::vector<Measurement> ms;
      if (meas) ms.push_back(std::move(*meas));
      if (walk && out.motion == MotionState::walking) {
        ms.push_back(std::move(*walk));
        out.walking_direction_fused = true;
      }
      kf_->update(ms);  // Eqs. 13-16; with one measurement Eqs. 7-9 or 10-12
      out.orientation_deg = kf_->state()(0);
      out.std_deg = std::sqrt(kf_->covariance()(0, 0));
      out.rate_deg_s = kf_->state()(1);
    }
    last_ = out;
    return out;
  }

  std::optional<OrientationState> state() const override { return last_; }

  void reset() override {
    kf_.reset();
    last_.reset();
    clear_recent();
    history_.clear();
  }

 private:
  static void check_input(double t, const std::optional<OrientationEstimate>& measured,
                          const Eigen::Vector2d& position,
                          const std::optional<Eigen::Vector2d>& velocity) {
    if (!std::isfinite(t)) throw BadInput(kSource, "timestamp is not finite");
    if (!position.allFinite()) throw BadInput(kSource, "floor position is not finite");
    if (velocity && !velocity->allFinite()) throw BadInput(kSource, "floor velocity is not finite");
    if (measured && !std::isfinite(measured->orientation_deg))
      throw BadInput(kSource, "measured orientation is not finite");
    if (measured && !(std::isfinite(measured->std_deg) && measured->std_deg > 0.0))
      throw BadInput(kSource, "measured std_deg must be finite and > 0, got " +
                                  std::to_string(measured->std_deg));
  }

  /// The caller's velocity, or Eqs. 5-6's displacement over the baseline divided by its time.
  Eigen::Vector2d floor_velocity(double t, const Eigen::Vector2d& position,
                                 const std::optional<Eigen::Vector2d>& velocity) {
    if (!history_.empty() && history_.back().first == t) history_.pop_back();
    history_.emplace_back(t, position);
    // The oldest sample kept is the newest one at least displacement_baseline_s old (or, when
    // none is, the previous frame).
    while (history_.size() > 2 && t - history_[1].first >= p_.displacement_baseline_s)
      history_.pop_front();
    if (velocity) return *velocity;
    if (history_.size() < 2) return Eigen::Vector2d::Zero();
    const auto& [t0, p0] = history_.front();
    return (position - p0) / (t - t0);
  }

  /// Records a rejected measurement; returns whether the recent measurements say the state is
  /// wrong: enough consecutive rejected ones agree with the walking direction, or enough of the
  /// window's rejected ones with each other.
  bool reject(double z_deg, const std::optional<double>& theta_deg) {
    remember(z_deg, true);
    walking_support_ = theta_deg && abs_diff_deg(*theta_deg, z_deg) <= p_.forward_gate_deg
                           ? walking_support_ + 1
                           : 0;
    if (walking_support_ >= p_.recovery_walking_measurements) return true;
    const auto agreeing = std::count_if(recent_.begin(), recent_.end(), [&](const auto& m) {
      return m.second && abs_diff_deg(m.first, z_deg) <= p_.recovery_spread_deg;
    });
    return agreeing >= p_.recovery_measurements;
  }

  void accept(double z_deg) {
    remember(z_deg, false);
    walking_support_ = 0;
  }

  void remember(double z_deg, bool rejected) {
    recent_.emplace_back(z_deg, rejected);
    if (static_cast<int>(recent_.size()) > p_.recovery_window) recent_.pop_front();
  }

  void clear_recent() {
    recent_.clear();
    walking_support_ = 0;
  }

  /// (Re)starts the filter at a measurement of alpha, with an unknown rate.
  void start(const Measurement& m) {
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
    P(0, 0) = m.R(0, 0);
    P(1, 1) = p_.initial_rate_std_deg_s * p_.initial_rate_std_deg_s;
    kf_.emplace(Eigen::Vector2d(m.z(0), 0.0), P, std::vector<int>{0});
    clear_recent();
  }

  /// Motion state from |theta - alpha|, with each boundary moved away from the last state.
  MotionState classify(double diff_deg) const {
    const MotionState prev = last_ ? last_->motion : MotionState::still;
    const double h = p_.angle_hysteresis_deg;
    double forward = p_.forward_gate_deg, backward = 180.0 - p_.backward_gate_deg;
    if (prev == MotionState::walking) forward += h;
    if (prev == MotionState::side_stepping) forward -= h, backward += h;
    if (prev == MotionState::walking_backwards) backward -= h;
    if (diff_deg <= forward) return MotionState::walking;
    if (diff_deg >= backward) return MotionState::walking_backwards;
    return MotionState::side_stepping;
  }

  OrientationTrackerParams p_;
  std::optional<KalmanFilter> kf_;
  std::optional<OrientationState> last_;
  /// The latest (up to recovery_window) measurements since the last start, oldest first, and
  /// whether each was rejected.
  std::deque<std::pair<double, bool>> recent_;
  int walking_support_ = 0;  ///< rejected measurements in a row near the walking direction
  std::deque<std::pair<double, Eigen::Vector2d>> history_;  ///< (t, floor position)
};

}  // namespace

std::unique_ptr<OrientationTracker> OrientationTracker::create(
    const OrientationTrackerParams& params) {
  params.validate();
  return std::make_unique<OrientationTrackerImpl>(params);
}

}  // namespace orient
