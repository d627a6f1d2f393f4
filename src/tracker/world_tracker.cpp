#include "orient/world_tracker.hpp"

#include <cmath>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/kalman.hpp"

namespace orient {
namespace {

constexpr const char* kSource = "world tracker";

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok)
    throw InvalidParams(std::string("WorldTrackerParams.") + field + " = " +
                        std::to_string(value) + ": " + rule);
}

class WorldTrackerImpl final : public WorldTracker {
 public:
  explicit WorldTrackerImpl(const WorldTrackerParams& p) : p_(p) {
    const double h = p.horizontal_position_std_m * p.horizontal_position_std_m;
    const double v = p.vertical_position_std_m * p.vertical_position_std_m;
    position_.H = Eigen::MatrixXd::Identity(3, 6);
    position_.R = Eigen::Vector3d(h, h, v).asDiagonal();
    q_ = Eigen::Vector3d(p.horizontal_acceleration_noise, p.horizontal_acceleration_noise,
                         p.vertical_acceleration_noise);
  }

  std::optional<WorldState> update(double t, const std::optional<Eigen::Vector3d>& measured) override {
    if (!std::isfinite(t)) throw BadInput(kSource, "timestamp is not finite");
    if (measured && !measured->allFinite()) throw BadInput(kSource, "position is not finite");
    if (last_ && t < last_->timestamp_s) reset();
    if (kf_ && measured && t - last_measured_s_ > p_.max_gap_s) kf_.reset();
    if (kf_ && t > last_->timestamp_s) {
      const double dt = t - last_->timestamp_s;
      kf_->predict(constant_velocity_F(3, dt), constant_velocity_Q(q_, dt));
    }
    bool restarted = false;
    if (measured) {
      position_.z = *measured;
      if (kf_ && kf_->mahalanobis2(position_) > p_.gate_sigma * p_.gate_sigma) kf_.reset();
      if (kf_) {
        kf_->update(position_);
      } else {
        Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
        x0.head<3>() = *measured;
        kf_.emplace(x0, p_.initial_variance * Eigen::MatrixXd::Identity(6, 6));
        kf_->update(position_);  // P0 = 10 I is a prior, not a measurement: fuse the first one
        restarted = true;
      }
      last_measured_s_ = t;
    }
    if (!kf_) return std::nullopt;
    WorldState s;
    s.timestamp_s = t;
    s.position_m = kf_->state().head<3>();
    s.velocity_mps = kf_->state().tail<3>();
    s.position_covariance = kf_->covariance().topLeftCorner<3, 3>();
    s.restarted = restarted;
    last_ = s;
    return last_;
  }

  std::optional<WorldState> state() const override { return last_; }

  void reset() override {
    kf_.reset();
    last_.reset();
  }

 private:
  WorldTrackerParams p_;
  Measurement position_;
  Eigen::Vector3d q_;
  std::optional<KalmanFilter> kf_;
  std::optional<WorldState> last_;
  double last_measured_s_ = 0.0;
};

}  // namespace

Eigen::Isometry3d world_from_ground(const Eigen::Isometry3d& world_from_camera,
                                    const GroundFrame& ground) {
  return world_from_camera * ground.ground_from_camera().inverse();
}

double ground_heading_in_world_deg(const Eigen::Isometry3d& world_from_ground) {
  const Eigen::Vector3d x = world_from_ground.linear().col(0);
  return wrap_deg(rad2deg(std::atan2(x.y(), x.x())));
}

Eigen::Vector3d estimate_position_noise_m(const std::vector<Eigen::Vector3d>& positions) {
  if (positions.size() < 3)
    throw InvalidParams("estimate_position_noise_m: needs at least 3 positions, got " +
                        std::to_string(positions.size()));
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (std::size_t k = 1; k + 1 < positions.size(); ++k)
    sum_sq += (positions[k + 1] - 2.0 * positions[k] + positions[k - 1]).cwiseAbs2();
  return (sum_sq / (6.0 * static_cast<double>(positions.size() - 2))).cwiseSqrt();
}

void WorldTrackerParams::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require(positive(horizontal_acceleration_noise), "horizontal_acceleration_noise",
          horizontal_acceleration_noise, "must be > 0");
  require(positive(vertical_acceleration_noise), "vertical_acceleration_noise",
          vertical_acceleration_noise, "must be > 0");
  require(positive(horizontal_position_std_m), "horizontal_position_std_m",
          horizontal_position_std_m, "must be > 0");
  require(positive(vertical_position_std_m), "vertical_position_std_m", vertical_position_std_m,
          "must be > 0");
  require(positive(initial_variance), "initial_variance", initial_variance, "must be > 0");
  require(positive(gate_sigma), "gate_sigma", gate_sigma, "must be > 0");
  require(positive(max_gap_s), "max_gap_s", max_gap_s, "must be > 0");
}

std::unique_ptr<WorldTracker> WorldTracker::create(const WorldTrackerParams& params) {
  params.validate();
  return std::make_unique<WorldTrackerImpl>(params);
}

}  // namespace orient
