#include "orient/draw.hpp"

#include <gtest/gtest.h>

#include "orient/error.hpp"

namespace orient {
namespace {

TEST(Draw, ColourizeMarksHolesBlackAndNearDiffersFromFar) {
  cv::Mat d(10, 10, CV_16UC1, cv::Scalar(1000));
  d(cv::Rect(0, 0, 5, 10)).setTo(5000);
  d.at<std::uint16_t>(9, 9) = 0;
  const cv::Mat c = colourize_depth(d, 0.001);
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(9, 9), cv::Vec3b(0, 0, 0));
  EXPECT_NE(c.at<cv::Vec3b>(0, 0), c.at<cv::Vec3b>(0, 9));
  // Near is red (high R), far is blue (high B).
  EXPECT_GT(c.at<cv::Vec3b>(0, 9)[2], c.at<cv::Vec3b>(0, 9)[0]);
  EXPECT_GT(c.at<cv::Vec3b>(0, 0)[0], c.at<cv::Vec3b>(0, 0)[2]);
  EXPECT_THROW(colourize_depth(cv::Mat(2, 2, CV_8UC1), 0.001), BadInput);
}

TEST(Draw, PersonDrawsTheBoxAndAnArrowThatPointsTheRightWay) {
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar::all(0));
  draw_person(img, Box{20, 20, 160, 160}, "", 90.0, {0, 255, 0});
  EXPECT_EQ(img.at<cv::Vec3b>(100, 20)[1], 255);  // box edge
  // Dial centre at (20 + 40 + 3, 20 + 40 + 3); +90 points right: green right of the centre.
  EXPECT_GT(img.at<cv::Vec3b>(63, 63 + 25)[1], 100);
  EXPECT_LT(img.at<cv::Vec3b>(63 + 25, 63)[1], 100);
  cv::Mat down(200, 200, CV_8UC3, cv::Scalar::all(0));
  draw_person(down, Box{20, 20, 160, 160}, "", 0.0, {0, 255, 0});
  EXPECT_GT(down.at<cv::Vec3b>(63 + 25, 63)[1], 100);  // 0 = toward the camera = down
}

TEST(Draw, ContactSheetTilesInAGrid) {
  std::vector<cv::Mat> tiles(5, cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 200)));
  const cv::Mat s = contact_sheet(tiles, 3, 32, {"a", "b"});
  EXPECT_EQ(s.cols, 3 * 34);
  EXPECT_EQ(s.rows, 2 * 26);
  EXPECT_EQ(s.at<cv::Vec3b>(20, 34 + 20)[2], 200);      // second tile
  EXPECT_EQ(s.at<cv::Vec3b>(26 + 20, 68 + 20)[2], 32);  // sixth slot is empty
  EXPECT_THROW(contact_sheet(tiles, 0, 32), InvalidParams);
}

}  // namespace
}  // namespace orient
