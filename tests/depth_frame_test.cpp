#include "orient/depth_frame.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "orient/error.hpp"

namespace orient {
namespace {

TEST(DepthFrame, MetresFromSixteenBit) {
  DepthFrame f;
  f.depth = cv::Mat(2, 3, CV_16UC1, cv::Scalar(2000));
  f.depth_scale = 0.001;
  EXPECT_FLOAT_EQ(f.metres_at(1, 1), 2.0f);
  const cv::Mat m = f.metres();
  EXPECT_EQ(m.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(m.at<float>(0, 2), 2.0f);
  EXPECT_NO_THROW(f.validate());
}

TEST(DepthFrame, ValidateRejectsWrongFrames) {
  DepthFrame f;
  EXPECT_THROW(f.validate("x.png"), BadInput);
  f.depth = cv::Mat(4, 4, CV_8UC1, cv::Scalar(1));
  try {
    f.validate("x.png");
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), "x.png");
    EXPECT_NE(e.reason().find("16-bit"), std::string::npos);
  }
  f.depth = cv::Mat(4, 4, CV_16UC1, cv::Scalar(1));
  f.colour = cv::Mat(3, 4, CV_8UC3);
  EXPECT_THROW(f.validate(), BadInput);
  f.colour.release();
  f.depth_scale = 0.0;
  EXPECT_THROW(f.validate(), BadInput);
}

TEST(DepthFrame, FloatNanIsNoReading) {
  cv::Mat d(2, 2, CV_32FC1, cv::Scalar(1.5f));
  d.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  d.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  d.at<float>(1, 0) = -2.0f;
  DepthFrame f;
  f.depth = d;
  EXPECT_THROW(f.validate(), BadInput);
  int replaced = 0;
  f.depth = sanitize_float_depth(d, &replaced);
  EXPECT_EQ(replaced, 3);
  EXPECT_FLOAT_EQ(f.depth.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(f.depth.at<float>(1, 1), 1.5f);
  EXPECT_NO_THROW(f.validate());
  EXPECT_THROW(sanitize_float_depth(cv::Mat(2, 2, CV_16UC1)), BadInput);
}

TEST(SensorRegion, IsWhatHoldsReadingsOrTheWholeImage) {
  // A Kinect v1's registered depth: no readings left of column 19, right of 593, above row 34.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(0));
  d(cv::Rect(19, 34, 575, 446)).setTo(2000);
  EXPECT_EQ(sensor_region(d), cv::Rect(19, 34, 575, 446));
  // One reading is enough for its column and row, if it lies on the examined lattice.
  d.setTo(0);
  d.at<std::uint16_t>(200, 100) = 1500;
  d.at<std::uint16_t>(300, 500) = 1500;
  d.at<std::uint16_t>(401, 600) = 1500;  // row 401 is not examined for columns
  EXPECT_EQ(sensor_region(d), cv::Rect(100, 200, 401, 101));
  // Nothing read, or float metres.
  EXPECT_EQ(sensor_region(cv::Mat(480, 640, CV_16UC1, cv::Scalar(0))), cv::Rect(0, 0, 640, 480));
  cv::Mat f(60, 80, CV_32FC1, cv::Scalar(0.0f));
  f(cv::Rect(4, 8, 70, 52)).setTo(1.25f);
  EXPECT_EQ(sensor_region(f), cv::Rect(4, 8, 70, 52));
}

}  // namespace
}  // namespace orient
