#include <gtest/gtest.h>

#include "orient/detector.hpp"

namespace orient {
namespace {

Detection det(double x, double y, double score) {
  const Box b{x, y, 40, 60};
  return {b, score, 2.0, b};
}

TEST(NonMaxSuppression, MergesDuplicatesIntoTheBestScoringOne) {
  const std::vector<Detection> kept =
      non_max_suppression({det(100, 50, 0.5), det(103, 52, 1.5), det(98, 49, 0.9)}, 0.4);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].score, 1.5);
  EXPECT_EQ(kept[0].box.x, 103);
}

TEST(NonMaxSuppression, KeepsSeparatePeopleBestFirst) {
  const std::vector<Detection> kept = non_max_suppression(
      {det(10, 10, 0.2), det(200, 10, 2.0), det(12, 11, 0.1), det(100, 100, 1.0)}, 0.4);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[0].score, 2.0);
  EXPECT_EQ(kept[1].score, 1.0);
  EXPECT_EQ(kept[2].score, 0.2);
}

TEST(NonMaxSuppression, TheThresholdDecidesWhatOverlapsTooMuch) {
  // Two boxes offset by half a width: IoU = 1/3.
  const std::vector<Detection> two = {det(0, 0, 1.0), det(20, 0, 0.5)};
  EXPECT_NEAR(iou(two[0].box, two[1].box), 1.0 / 3.0, 1e-12);
  EXPECT_EQ(non_max_suppression(two, 0.3).size(), 1u);
  EXPECT_EQ(non_max_suppression(two, 0.4).size(), 2u);
  EXPECT_TRUE(non_max_suppression({}, 0.4).empty());
}

TEST(NonMaxSuppression, EqualScoresKeepTheEarlierOne) {
  const std::vector<Detection> kept = non_max_suppression({det(0, 0, 1.0), det(2, 0, 1.0)}, 0.4);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].box.x, 0);
}

}  // namespace
}  // namespace orient
