#include "orient/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "orient/error.hpp"

namespace orient {
namespace {

TEST(Angles, WrapIntoHalfOpenRange) {
  EXPECT_DOUBLE_EQ(wrap_deg(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_deg(180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-180.0), 180.0);  // (-180, 180]: -180 becomes 180
  EXPECT_DOUBLE_EQ(wrap_deg(190.0), -170.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-190.0), 170.0);
  EXPECT_DOUBLE_EQ(wrap_deg(540.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-540.0), 180.0);
  EXPECT_NEAR(wrap_deg(721.5), 1.5, 1e-12);
  EXPECT_TRUE(std::isnan(wrap_deg(std::nan(""))));
}

TEST(Angles, DifferenceAcrossTheWrap) {
  EXPECT_DOUBLE_EQ(diff_deg(-170.0, 170.0), 20.0);
  EXPECT_DOUBLE_EQ(diff_deg(170.0, -170.0), -20.0);
  EXPECT_DOUBLE_EQ(diff_deg(179.0, -179.0), -2.0);
  EXPECT_DOUBLE_EQ(abs_diff_deg(-179.0, 179.0), 2.0);
  EXPECT_DOUBLE_EQ(abs_diff_deg(0.0, 180.0), 180.0);
  EXPECT_DOUBLE_EQ(abs_diff_deg(90.0, -90.0), 180.0);
  EXPECT_DOUBLE_EQ(abs_diff_deg(45.0, 45.0), 0.0);
}

TEST(Angles, CircularMeanAcrossTheWrap) {
  auto m = circular_mean_deg({170.0, -170.0});
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(std::abs(*m), 180.0, 1e-9);  // not 0, the arithmetic mean
  m = circular_mean_deg({-10.0, 10.0, 30.0});
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(*m, 10.0, 0.01);  // atan2(sin 30, 2 cos 10 + cos 30)
  m = circular_mean_deg({0.0, 90.0}, {3.0, 1.0});
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(*m, 18.43, 0.01);  // atan2(1, 3)
}

TEST(Angles, CircularMeanUndefined) {
  EXPECT_FALSE(circular_mean_deg({}).has_value());
  EXPECT_FALSE(circular_mean_deg({0.0, 180.0}).has_value());
  EXPECT_FALSE(circular_mean_deg({10.0}, {0.0}).has_value());
  EXPECT_THROW(circular_mean_deg({10.0, 20.0}, {1.0}), InvalidParams);
  EXPECT_THROW(circular_mean_deg({10.0}, {-1.0}), InvalidParams);
}

TEST(Angles, TwelveClasses) {
  EXPECT_EQ(orientation_class(0.0), 5);
  EXPECT_EQ(orientation_class(180.0), 11);
  EXPECT_EQ(orientation_class(-180.0), 11);
  EXPECT_EQ(orientation_class(-150.0), 0);
  EXPECT_EQ(orientation_class(14.9), 5);
  EXPECT_EQ(orientation_class(15.1), 6);
  EXPECT_EQ(orientation_class(-175.0), 11);
  EXPECT_EQ(orientation_class(175.0), 11);
  EXPECT_EQ(orientation_class(359.0), 5);
  for (int i = 0; i < kNumOrientationClasses; ++i) {
    EXPECT_EQ(orientation_class(class_angle_deg(i)), i);
  }
  EXPECT_DOUBLE_EQ(class_angle_deg(11), 180.0);
  EXPECT_DOUBLE_EQ(class_angle_deg(0), -150.0);
  EXPECT_THROW(class_angle_deg(12), InvalidParams);
  EXPECT_THROW(orientation_class(std::nan("")), InvalidParams);
}

TEST(Angles, DegreesAndRadians) {
  EXPECT_NEAR(deg2rad(180.0), kPi, 1e-15);
  EXPECT_NEAR(rad2deg(kPi / 2), 90.0, 1e-12);
}

}  // namespace
}  // namespace orient
