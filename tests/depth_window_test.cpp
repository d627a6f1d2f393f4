#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "orient/detector.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

// A float frame: a flat wall at wall_m with a person-like slab (a rectangle with a head) at
// person_m in front of it.
DepthFrame slab_frame(float person_m, float wall_m) {
  DepthFrame f;
  f.depth = cv::Mat(240, 320, CV_32FC1, cv::Scalar(wall_m));
  cv::rectangle(f.depth, cv::Rect(130, 80, 60, 120), cv::Scalar(person_m), cv::FILLED);
  cv::ellipse(f.depth, cv::Point(160, 65), cv::Size(14, 18), 0, 0, 360, cv::Scalar(person_m),
              cv::FILLED);
  return f;
}

const Box kWindow{115, 45, 90, 120};

TEST(NormaliseDepthWindow, HasTheLayoutsSizeAndTheChestAsReference) {
  const HogDepthLayout layout;
  const auto w = normalise_depth_window(slab_frame(2.0f, 4.0f), kWindow, layout);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->image.type(), CV_8UC1);
  EXPECT_EQ(w->image.cols, 72);
  EXPECT_EQ(w->image.rows, 96);
  EXPECT_FLOAT_EQ(static_cast<float>(w->reference_depth_m), 2.0f);
  // The person sits at the reference (128); the centre pixel is on the chest.
  EXPECT_EQ(w->image.at<std::uint8_t>(48, 36), 128);
}

TEST(NormaliseDepthWindow, FlattensEverythingBeyondTheMarginToOneBackgroundValue) {
  const HogDepthLayout layout;
  const std::uint8_t background =
      cv::saturate_cast<std::uint8_t>(128.0 - layout.depth_gain_per_m * layout.background_margin_m);
  // A wall 1 m or 3 m behind the person gives the same image: only the silhouette matters.
  const auto near = normalise_depth_window(slab_frame(2.0f, 3.0f), kWindow, layout);
  const auto far = normalise_depth_window(slab_frame(2.0f, 5.0f), kWindow, layout);
  ASSERT_TRUE(near && far);
  EXPECT_EQ(cv::norm(near->image, far->image, cv::NORM_INF), 0.0);
  EXPECT_EQ(near->image.at<std::uint8_t>(2, 2), background);
  // A surface within the margin keeps its relief: 0.2 m behind is 0.2 * gain darker.
  DepthFrame f = slab_frame(2.0f, 2.2f);
  const auto within = normalise_depth_window(f, kWindow, layout);
  ASSERT_TRUE(within);
  EXPECT_EQ(within->image.at<std::uint8_t>(2, 2),
            cv::saturate_cast<std::uint8_t>(128.0 - 0.2 * layout.depth_gain_per_m));
}

TEST(NormaliseDepthWindow, ShowsWhatIsInFrontOfThePersonAsBackground) {
  HogDepthLayout layout;
  const std::uint8_t background =
      cv::saturate_cast<std::uint8_t>(128.0 - layout.depth_gain_per_m * layout.background_margin_m);
  // Somebody 1 m nearer covers the person's right shoulder (window columns 0.7-1.0 and rows
  // 0.2-0.6 of the window), away from the chest that sets z_ref.
  DepthFrame f = slab_frame(2.0f, 4.0f);
  cv::rectangle(f.depth, cv::Rect(178, 70, 30, 48), cv::Scalar(1.0f), cv::FILLED);
  const auto w = normalise_depth_window(f, kWindow, layout);
  ASSERT_TRUE(w);
  EXPECT_FLOAT_EQ(static_cast<float>(w->reference_depth_m), 2.0f);
  EXPECT_EQ(w->image.at<std::uint8_t>(30, 66), background);
  // Within the margin (a hand 0.4 m in front of the chest) it is part of the person.
  cv::rectangle(f.depth, cv::Rect(178, 70, 30, 48), cv::Scalar(1.6f), cv::FILLED);
  EXPECT_EQ(normalise_depth_window(f, kWindow, layout)->image.at<std::uint8_t>(30, 66),
            cv::saturate_cast<std::uint8_t>(128.0 + 0.4 * layout.depth_gain_per_m));
  // Off, the occluder saturates near.
  layout.occluder_margin_m = 0.0;
  cv::rectangle(f.depth, cv::Rect(178, 70, 30, 48), cv::Scalar(1.0f), cv::FILLED);
  EXPECT_EQ(normalise_depth_window(f, kWindow, layout)->image.at<std::uint8_t>(30, 66), 255);
}

TEST(NormaliseDepthWindow, FillsHolesFromTheNearestValidSampleOfTheRow) {
  const HogDepthLayout layout;
  DepthFrame clean = slab_frame(2.0f, 4.0f);
  DepthFrame holed = slab_frame(2.0f, 4.0f);
  // A dropout inside the chest and one in the background.
  cv::rectangle(holed.depth, cv::Rect(150, 120, 12, 10), cv::Scalar(0.0f), cv::FILLED);
  cv::rectangle(holed.depth, cv::Rect(117, 150, 6, 6), cv::Scalar(0.0f), cv::FILLED);
  const auto a = normalise_depth_window(clean, kWindow, layout);
  const auto b = normalise_depth_window(holed, kWindow, layout);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(cv::norm(a->image, b->image, cv::NORM_INF), 0.0);

  // A row with no valid sample at all takes the background value.
  DepthFrame row_gone = slab_frame(2.0f, 4.0f);
  row_gone.depth.rowRange(150, 152).setTo(0.0f);
  const auto c = normalise_depth_window(row_gone, kWindow, layout);
  ASSERT_TRUE(c);
  const int j = static_cast<int>((150.5 - kWindow.y) / kWindow.h * 96);
  cv::Mat row = c->image.row(j);
  EXPECT_EQ(cv::countNonZero(row != c->image.at<std::uint8_t>(0, 0)), 0);
}

TEST(NormaliseDepthWindow, IsInvariantToAConstantDepthOffset) {
  const HogDepthLayout layout;
  DepthFrame f = slab_frame(2.0f, 2.3f);
  // Body relief: the chest recedes by up to 0.1 m toward its sides.
  for (int y = 80; y < 200; ++y)
    for (int x = 130; x < 190; ++x) f.depth.at<float>(y, x) += 0.0937f * std::abs(x - 160) / 30.0f;
  DepthFrame shifted = f;
  shifted.depth = f.depth.clone();
  shifted.depth += 1.75f;
  const auto a = normalise_depth_window(f, kWindow, layout);
  const auto b = normalise_depth_window(shifted, kWindow, layout);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(b->reference_depth_m - a->reference_depth_m, 1.75, 1e-5);
  // Float rounding of d + offset may flip a level at an exact .5; nothing more.
  EXPECT_LE(cv::norm(a->image, b->image, cv::NORM_INF), 1.0);
  EXPECT_GE(cv::countNonZero(a->image == b->image), 96 * 72 * 99 / 100);
  // The relief is really there (not all flat).
  double lo = 0, hi = 0;
  cv::minMaxLoc(a->image(cv::Rect(20, 40, 32, 40)), &lo, &hi);
  EXPECT_GT(hi - lo, 8.0);
}

TEST(NormaliseDepthWindow, TreatsSamplesOutsideTheImageAsBackground) {
  const HogDepthLayout layout;
  DepthFrame f = slab_frame(2.0f, 2.1f);  // the wall is within the margin: not background
  const Box off_top{115, -60, 90, 120};   // the upper half lies above the image
  const auto w = normalise_depth_window(f, off_top, layout);
  ASSERT_TRUE(w);
  const std::uint8_t background =
      cv::saturate_cast<std::uint8_t>(128.0 - layout.depth_gain_per_m * layout.background_margin_m);
  EXPECT_EQ(w->image.at<std::uint8_t>(5, 5), background);
  EXPECT_NE(w->image.at<std::uint8_t>(90, 5), background);
}

TEST(NormaliseDepthWindow, TreatsABandWithoutDepthAtTheImageEdgeAsOutsideTheImage) {
  // The sensor sees nothing right of column 180 (a Kinect's band): the person's right part is
  // cut by the view. Samples there are background, as beyond the image's border, not holes
  // filled from the body beside them; a hole inside the view still is filled.
  const HogDepthLayout layout;
  DepthFrame f = slab_frame(2.0f, 2.1f);
  f.depth.colRange(180, 320).setTo(0.0f);
  f.depth.at<float>(150, 150) = 0.0f;
  const auto w = normalise_depth_window(f, kWindow, layout);
  ASSERT_TRUE(w);
  const std::uint8_t background =
      cv::saturate_cast<std::uint8_t>(128.0 - layout.depth_gain_per_m * layout.background_margin_m);
  const int band = static_cast<int>(std::ceil((180 - kWindow.x) / kWindow.w * 72));
  for (int i = band; i < 72; ++i) EXPECT_EQ(w->image.at<std::uint8_t>(60, i), background) << i;
  EXPECT_EQ(w->image.at<std::uint8_t>(60, band - 2), 128);
  EXPECT_EQ(w->image.at<std::uint8_t>(84, 28), 128);  // the hole at (150, 150)
}

TEST(NormaliseDepthWindow, IsEmptyWithoutValidDepthAndRejectsBadFrames) {
  const HogDepthLayout layout;
  DepthFrame zeros;
  zeros.depth = cv::Mat(240, 320, CV_16UC1, cv::Scalar(0));
  EXPECT_FALSE(normalise_depth_window(zeros, kWindow, layout));
  EXPECT_FALSE(normalise_depth_window(slab_frame(2.0f, 4.0f), Box{5000, 5000, 90, 120}, layout));
  EXPECT_FALSE(normalise_depth_window(slab_frame(2.0f, 4.0f), Box{10, 10, 0, 120}, layout));
  EXPECT_THROW(normalise_depth_window(DepthFrame{}, kWindow, layout), BadInput);
  HogDepthLayout bad;
  bad.depth_gain_per_m = 0.0;
  EXPECT_THROW(normalise_depth_window(slab_frame(2.0f, 4.0f), kWindow, bad), InvalidParams);
}

TEST(NormaliseDepthWindow, ReadsSixteenBitFramesLikeFloatOnes) {
  const HogDepthLayout layout;
  const DepthFrame f = slab_frame(2.0f, 4.0f);
  DepthFrame u16;
  f.depth.convertTo(u16.depth, CV_16UC1, 1000.0);
  u16.depth_scale = 0.001;
  const auto a = normalise_depth_window(f, kWindow, layout);
  const auto b = normalise_depth_window(u16, kWindow, layout);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(cv::norm(a->image, b->image, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace orient
