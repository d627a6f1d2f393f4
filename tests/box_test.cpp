#include "orient/box.hpp"

#include <gtest/gtest.h>

namespace orient {
namespace {

TEST(Box, IouOfIdenticalDisjointAndHalfOverlapping) {
  const Box a{10, 10, 20, 40};
  EXPECT_DOUBLE_EQ(iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(iou(a, Box{100, 100, 5, 5}), 0.0);
  EXPECT_NEAR(iou(a, Box{20, 10, 20, 40}), 400.0 / 1200.0, 1e-12);
  EXPECT_DOUBLE_EQ(iou(a, Box{}), 0.0);
}

TEST(Box, IntersectAndContain) {
  const Box b = intersect(Box{0, 0, 10, 10}, Box{5, 5, 10, 10});
  EXPECT_EQ(b, (Box{5, 5, 5, 5}));
  EXPECT_TRUE(intersect(Box{0, 0, 1, 1}, Box{2, 2, 1, 1}).empty());
  EXPECT_TRUE(b.contains(5, 5));
  EXPECT_FALSE(b.contains(10, 10));
  EXPECT_DOUBLE_EQ(Box::from_center(10, 20, 4, 6).x, 8.0);
  EXPECT_DOUBLE_EQ(b.cx(), 7.5);
}

TEST(Box, InsideShareIsTheFirstBoxsAreaInsideTheSecond) {
  EXPECT_DOUBLE_EQ(inside_share(Box{0, 0, 10, 10}, Box{5, 0, 20, 20}), 0.5);
  EXPECT_DOUBLE_EQ(inside_share(Box{5, 0, 20, 20}, Box{0, 0, 10, 10}), 0.125);
  EXPECT_DOUBLE_EQ(inside_share(Box{2, 2, 3, 3}, Box{0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(inside_share(Box{0, 0, 0, 10}, Box{0, 0, 10, 10}), 0.0);
}

TEST(Box, RectIsClippedToTheImage) {
  const cv::Rect r = Box{-5.5, 470.2, 20, 30}.to_rect(640, 480);
  EXPECT_EQ(r, cv::Rect(0, 470, 15, 10));
  EXPECT_TRUE((Box{700, 10, 5, 5}.to_rect(640, 480).empty()));
}

TEST(Box, Border) {
  EXPECT_TRUE(touches_border(Box{0, 100, 50, 50}, 640, 480));
  EXPECT_TRUE(touches_border(Box{600, 100, 50, 50}, 640, 480));
  EXPECT_FALSE(touches_border(Box{100, 100, 50, 50}, 640, 480));
  // Within what a Kinect v1 sees (columns 19-593, rows 34-477), not only within the image.
  const cv::Rect view(19, 34, 575, 444);
  EXPECT_TRUE(touches_border(Box{550, 100, 44, 50}, view));
  EXPECT_TRUE(touches_border(Box{20, 100, 50, 50}, view));
  EXPECT_TRUE(touches_border(Box{300, 30, 50, 50}, view));
  EXPECT_FALSE(touches_border(Box{550, 100, 40, 50}, view));
  EXPECT_FALSE(touches_border(Box{300, 36, 50, 50}, view));
}

}  // namespace
}  // namespace orient
