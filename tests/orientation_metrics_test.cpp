#include <gtest/gtest.h>

#include <limits>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/evaluation.hpp"

namespace orient {
namespace {

TEST(OrientationEvaluator, ScoresAcrossTheWrapAndCountsMisses) {
  OrientationEvaluator e;
  e.add(179.0, -179.0);  // 2 degrees apart across +-180, same class 180
  e.add(-170.0, 10.0);   // a front/back flip (180 off)
  e.add(30.0, 55.0);     // 25 off: within 45, not 20; class 60 vs 30
  e.add(0.0, std::nullopt);  // not found
  const OrientationMetrics m = e.metrics();
  EXPECT_EQ(m.truths, 4u);
  EXPECT_EQ(m.matched, 3u);
  EXPECT_NEAR(m.maae_deg, (2.0 + 180.0 + 25.0) / 3.0, 1e-9);
  EXPECT_NEAR(m.median_error_deg, 25.0, 1e-9);
  EXPECT_NEAR(m.accuracy_20, 1.0 / 4.0, 1e-12) << "a miss counts as wrong";
  EXPECT_NEAR(m.accuracy_45, 2.0 / 4.0, 1e-12);
  EXPECT_NEAR(m.class_accuracy, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.flip_rate, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(m.confusion[orientation_class(180.0)][orientation_class(180.0)], 1u);
  EXPECT_EQ(m.confusion[orientation_class(-170.0)][orientation_class(10.0)], 1u);
  EXPECT_EQ(m.confusion[orientation_class(30.0)][orientation_class(60.0)], 1u);
}

TEST(OrientationEvaluator, EmptyIsZeroAndNaNIsRefused) {
  OrientationEvaluator e;
  EXPECT_EQ(e.metrics().truths, 0u);
  EXPECT_EQ(e.metrics().maae_deg, 0.0);
  EXPECT_THROW(e.add(std::numeric_limits<double>::quiet_NaN(), 0.0), InvalidParams);
  EXPECT_THROW(e.add(0.0, std::numeric_limits<double>::infinity()), InvalidParams);
}

}  // namespace
}  // namespace orient
