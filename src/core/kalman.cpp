#include "orient/kalman.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <string>
#include <utility>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {

KalmanFilter::KalmanFilter(Eigen::VectorXd x0, Eigen::MatrixXd P0, std::vector<int> angular_states)
    : x_(std::move(x0)), P_(std::move(P0)), angular_(std::move(angular_states)) {
  if (x_.size() == 0 || P_.rows() != x_.size() || P_.cols() != x_.size())
    throw InvalidParams("KalmanFilter: P0 must be square with the size of x0");
  for (int i : angular_)
    if (i < 0 || i >= x_.size()) throw InvalidParams("KalmanFilter: angular state index out of range");
  if (!x_.allFinite() || !P_.allFinite()) throw InvalidParams("KalmanFilter: x0/P0 not finite");
  wrap_state();
}

void KalmanFilter::predict(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q) {
  if (F.rows() != x_.size() || F.cols() != x_.size() || Q.rows() != x_.size() ||
      Q.cols() != x_.size())
    throw InvalidParams("KalmanFilter::predict: F and Q must be n x n");
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  wrap_state();
}

void KalmanFilter::check(const Measurement& m) const {
  const auto k = m.z.size();
  if (k == 0 || m.H.rows() != k || m.H.cols() != x_.size() || m.R.rows() != k || m.R.cols() != k)
    throw InvalidParams("KalmanFilter: measurement sizes inconsistent (z k, H k x n, R k x k)");
  if (!m.z.allFinite()) throw InvalidParams("KalmanFilter: measurement is not finite");
  for (int r : m.angular_rows)
    if (r < 0 || r >= k) throw InvalidParams("KalmanFilter: angular row out of range");
}

Eigen::VectorXd KalmanFilter::innovation(const Measurement& m) const {
  Eigen::VectorXd y = m.z - m.H * x_;
  for (int r : m.angular_rows) y(r) = wrap_deg(y(r));
  return y;
}

void KalmanFilter::update(const Measurement& m) {
  check(m);
  const Eigen::VectorXd y = innovation(m);
  const Eigen::MatrixXd S = m.H * P_ * m.H.transpose() + m.R;
  const Eigen::MatrixXd K = P_ * m.H.transpose() * S.inverse();
  x_ += K * y;
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(x_.size(), x_.size()) - K * m.H;
  P_ = I_KH * P_ * I_KH.transpose() + K * m.R * K.transpose();  // Joseph form stays symmetric PSD
  wrap_state();
}

void KalmanFilter::update(const std::vector<Measurement>& ms) {
  if (ms.empty()) return;
  Eigen::MatrixXd info = P_.inverse();
  Eigen::VectorXd gain_sum = Eigen::VectorXd::Zero(x_.size());
  for (const Measurement& m : ms) {
    check(m);
    const Eigen::MatrixXd Ht_Rinv = m.H.transpose() * m.R.inverse();
    info += Ht_Rinv * m.H;
    gain_sum += Ht_Rinv * innovation(m);  // innovations all taken at the prior x
  }
  P_ = info.inverse();
  P_ = 0.5 * (P_ + P_.transpose());
  x_ += P_ * gain_sum;
  wrap_state();
}

double KalmanFilter::mahalanobis2(const Measurement& m) const {
  check(m);
  const Eigen::VectorXd y = innovation(m);
  const Eigen::MatrixXd S = m.H * P_ * m.H.transpose() + m.R;
  return y.dot(S.ldlt().solve(y));
}

void KalmanFilter::set_state(const Eigen::VectorXd& x) {
  if (x.size() != x_.size() || !x.allFinite()) throw InvalidParams("KalmanFilter::set_state: bad x");
  x_ = x;
  wrap_state();
}

void KalmanFilter::set_covariance(const Eigen::MatrixXd& P) {
  if (P.rows() != x_.size() || P.cols() != x_.size() || !P.allFinite())
    throw InvalidParams("KalmanFilter::set_covariance: bad P");
  P_ = P;
}

void KalmanFilter::wrap_state() {
  for (int i : angular_) x_(i) = wrap_deg(x_(i));
}

Eigen::MatrixXd constant_velocity_F(int n, double dt) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  F.topRightCorner(n, n) = dt * Eigen::MatrixXd::Identity(n, n);
  return F;
}

Eigen::MatrixXd constant_velocity_Q(const Eigen::VectorXd& q, double dt) {
  const auto n = q.size();
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Q(i, i) = q(i) * dt * dt * dt / 3.0;
    Q(i, n + i) = Q(n + i, i) = q(i) * dt * dt / 2.0;
    Q(n + i, n + i) = q(i) * dt;
  }
  return Q;
}

}  // namespace orient
