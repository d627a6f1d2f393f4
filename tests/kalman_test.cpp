#include "orient/kalman.hpp"

#include <gtest/gtest.h>

#include <random>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

Measurement scalar(double z, double r, std::vector<int> angular = {}) {
  return {Eigen::VectorXd::Constant(1, z), Eigen::MatrixXd::Identity(1, 1),
          Eigen::MatrixXd::Constant(1, 1, r), std::move(angular)};
}

TEST(KalmanFilter, StaticValueMatchesTheAnalyticPosterior) {
  KalmanFilter kf(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Constant(1, 1, 100.0));
  const std::vector<double> zs = {1.0, 3.0, 2.0, 2.5};
  for (double z : zs) kf.update(scalar(z, 1.0));
  const double info = 1.0 / 100.0 + zs.size() / 1.0;
  EXPECT_NEAR(kf.covariance()(0, 0), 1.0 / info, 1e-12);
  EXPECT_NEAR(kf.state()(0), (1.0 + 3.0 + 2.0 + 2.5) / info, 1e-9);
}

TEST(KalmanFilter, InformationFormEqualsSequentialUpdates) {
  Eigen::MatrixXd P0(2, 2);
  P0 << 4.0, 0.5, 0.5, 2.0;
  Measurement a{Eigen::Vector2d(1.0, -1.0), Eigen::MatrixXd::Identity(2, 2),
                Eigen::Matrix2d::Identity() * 0.5, {}};
  Measurement b{Eigen::VectorXd::Constant(1, 0.3), Eigen::RowVector2d(1.0, 1.0),
                Eigen::MatrixXd::Constant(1, 1, 0.2), {}};
  KalmanFilter seq(Eigen::Vector2d(0.2, 0.1), P0);
  seq.update(a);
  seq.update(b);
  KalmanFilter joint(Eigen::Vector2d(0.2, 0.1), P0);
  joint.update(std::vector<Measurement>{a, b});
  EXPECT_TRUE(seq.state().isApprox(joint.state(), 1e-9));
  EXPECT_TRUE(seq.covariance().isApprox(joint.covariance(), 1e-9));
}

TEST(KalmanFilter, AngleUpdateCrossesTheWrapTheShortWay) {
  KalmanFilter kf(Eigen::VectorXd::Constant(1, 170.0), Eigen::MatrixXd::Constant(1, 1, 1.0), {0});
  kf.update(scalar(-170.0, 1.0, {0}));
  // Halfway between 170 and -170 the short way is 180, not 0.
  EXPECT_NEAR(std::abs(kf.state()(0)), 180.0, 1e-9);
  kf.update(scalar(-160.0, 1e-6, {0}));
  EXPECT_NEAR(kf.state()(0), -160.0, 1e-3);
}

TEST(KalmanFilter, ConstantVelocityRecoversTheRate) {
  const double dt = 1.0 / 30.0;
  KalmanFilter kf(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() * 10.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::MatrixXd F = constant_velocity_F(1, dt);
  const Eigen::MatrixXd Q = constant_velocity_Q(Eigen::VectorXd::Constant(1, 0.01), dt);
  Measurement m{Eigen::VectorXd(1), Eigen::RowVector2d(1.0, 0.0),
                Eigen::MatrixXd::Constant(1, 1, 1e-4), {}};
  for (int k = 1; k <= 150; ++k) {
    kf.predict(F, Q);
    m.z(0) = 0.8 * k * dt + noise(rng);
    kf.update(m);
  }
  EXPECT_NEAR(kf.state()(1), 0.8, 0.05);
  EXPECT_NEAR(kf.state()(0), 0.8 * 150 * dt, 0.02);
}

TEST(KalmanFilter, MahalanobisGrowsWithDistance) {
  KalmanFilter kf(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Constant(1, 1, 1.0));
  EXPECT_NEAR(kf.mahalanobis2(scalar(2.0, 1.0)), 2.0, 1e-12);  // 2^2 / (1 + 1)
  EXPECT_GT(kf.mahalanobis2(scalar(4.0, 1.0)), kf.mahalanobis2(scalar(2.0, 1.0)));
}

TEST(KalmanFilter, RejectsInconsistentSizes) {
  EXPECT_THROW(KalmanFilter(Eigen::Vector2d::Zero(), Eigen::Matrix3d::Identity()), InvalidParams);
  EXPECT_THROW(KalmanFilter(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity(), {2}),
               InvalidParams);
  KalmanFilter kf(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  EXPECT_THROW(kf.update(scalar(1.0, 1.0)), InvalidParams);  // H is 1x1, state is 2
  EXPECT_THROW(kf.predict(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()),
               InvalidParams);
  Measurement nan{Eigen::VectorXd::Constant(2, std::nan("")), Eigen::Matrix2d::Identity(),
                  Eigen::Matrix2d::Identity(), {}};
  EXPECT_THROW(kf.update(nan), InvalidParams);
}

}  // namespace
}  // namespace orient
