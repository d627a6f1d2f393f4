#pragma once
// One linear Kalman filter for every filter in orient: the box tracker (000 Eq. 3), the
// orientation tracker, the fusion of orientation and walking direction (000 Eqs. 7-16) and the
// world-frame person filter (002 Eqs. 17-24). Angular components (degrees) are wrapped through
// orient/angles.hpp, in the state and in the innovation.

#include <Eigen/Core>
#include <vector>

namespace orient {

/// One measurement z = H x + v, v ~ N(0, R). `angular_rows` lists the rows of z that are angles
/// in degrees: their innovation is wrapped to (-180, 180].
struct Measurement {
  Eigen::VectorXd z;
  Eigen::MatrixXd H;
  Eigen::MatrixXd R;
  std::vector<int> angular_rows;
};

class KalmanFilter {
 public:
  /// x0: initial state; P0: its covariance (square, size of x0, symmetric positive definite).
  /// angular_states: indices of state components that are angles in degrees (wrapped after
  /// every predict and update). Throws InvalidParams on inconsistent sizes.
  KalmanFilter(Eigen::VectorXd x0, Eigen::MatrixXd P0, std::vector<int> angular_states = {});

  /// x = F x, P = F P F^T + Q.
  void predict(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q);

  /// The standard (Joseph-form) update with one measurement.
  void update(const Measurement& m);

  /// The information-form update of several simultaneous measurements (000 Eqs. 13-16):
  /// P^-1 = P^-1 + sum H_i^T R_i^-1 H_i, x = x + sum P H_i^T R_i^-1 (z_i - H_i x).
  void update(const std::vector<Measurement>& ms);

  /// Squared Mahalanobis distance of a measurement from the prediction (for gating/assignment).
  double mahalanobis2(const Measurement& m) const;

  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  /// Overwrites the state (e.g. to re-initialise one component); covariance unchanged.
  void set_state(const Eigen::VectorXd& x);
  void set_covariance(const Eigen::MatrixXd& P);

 private:
  Eigen::VectorXd innovation(const Measurement& m) const;
  void check(const Measurement& m) const;
  void wrap_state();

  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<int> angular_;
};

/// F and Q of a constant-velocity model for `n` position-like quantities followed by their `n`
/// rates (state [p_1..p_n, v_1..v_n]), with white-acceleration noise of spectral density q_i.
Eigen::MatrixXd constant_velocity_F(int n, double dt);
Eigen::MatrixXd constant_velocity_Q(const Eigen::VectorXd& q, double dt);

}  // namespace orient
