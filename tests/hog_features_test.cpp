#include "detector/hog_features.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "orient/detector.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

TEST(HogDepthLayout, DefaultsAreThe000DocumentsLayout) {
  const HogDepthLayout layout;
  EXPECT_EQ(layout.window_width_px, 72);
  EXPECT_EQ(layout.window_height_px, 96);
  // 8 x 11 blocks of 2 x 2 cells of 9 bins.
  EXPECT_EQ(layout.feature_size(), 3168);
  EXPECT_NO_THROW(layout.validate());
}

TEST(HogFeatures, HaveTheLayoutsSizeAndRespondToEdges) {
  const HogDepthLayout layout;
  cv::Mat flat(96, 72, CV_8UC1, cv::Scalar(53));
  const std::vector<float> none = hog_features(flat, layout);
  ASSERT_EQ(static_cast<int>(none.size()), 3168);
  EXPECT_EQ(cv::norm(none, cv::NORM_INF), 0.0);  // no gradient, no histogram

  cv::Mat edge = flat.clone();
  edge.colRange(36, 72).setTo(128);  // a vertical silhouette edge
  const std::vector<float> f = hog_features(edge, layout);
  ASSERT_EQ(f.size(), none.size());
  EXPECT_GT(cv::norm(f, cv::NORM_INF), 0.1);
  // A vertical edge has horizontal gradients, at 0 degrees: OpenCV splits them between the first
  // and the last bin (bin centres at 10 and 170 degrees); the other bins stay empty.
  double horizontal = 0.0, others = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i)
    (i % 9 == 0 || i % 9 == 8 ? horizontal : others) += f[i];
  EXPECT_GT(horizontal, 0.0);
  EXPECT_LT(others, 1e-3 * horizontal);
}

TEST(HogBatch, GivesEachWindowTheFeaturesItHasAlone) {
  const HogDepthLayout layout;
  const detail::HogComputer hog(layout);
  cv::RNG rng(7);
  std::vector<cv::Mat> windows(5);
  for (cv::Mat& w : windows) {
    w.create(96, 72, CV_8UC1);
    rng.fill(w, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(w, w, cv::Size(5, 5), 1.5);
  }
  windows[2].colRange(0, 20).setTo(255);  // strong edges at a tile's border
  windows[3].setTo(53);
  detail::HogBatch batch(hog, windows.size() + 2);  // room to spare
  for (const cv::Mat& w : windows) batch.add(w);
  std::vector<float> all;
  batch.compute(all);
  const std::size_t n = static_cast<std::size_t>(layout.feature_size());
  ASSERT_EQ(all.size(), windows.size() * n);
  for (std::size_t k = 0; k < windows.size(); ++k) {
    std::vector<float> alone;
    hog.compute(windows[k], alone);
    EXPECT_TRUE(std::equal(alone.begin(), alone.end(), all.begin() + k * n)) << "window " << k;
  }
  EXPECT_THROW(batch.add(windows[0].colRange(0, 64)), InvalidParams);
  batch.add(windows[0]);
  batch.add(windows[1]);
  EXPECT_THROW(batch.add(windows[0]), InvalidParams);  // beyond its capacity
}

TEST(HogFeatures, RejectImagesOfTheWrongSizeOrType) {
  const HogDepthLayout layout;
  EXPECT_THROW(hog_features(cv::Mat(64, 48, CV_8UC1, cv::Scalar(0)), layout), InvalidParams);
  EXPECT_THROW(hog_features(cv::Mat(96, 72, CV_32FC1, cv::Scalar(0)), layout), InvalidParams);
}

TEST(HogDepthLayout, ValidateNamesTheField) {
  HogDepthLayout layout;
  layout.window_width_px = 70;  // not block + k * stride
  try {
    layout.validate();
    FAIL() << "a window cv::HOGDescriptor cannot tile was accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("window_width_px"), std::string::npos);
  }
  layout = HogDepthLayout{};
  layout.reference_left_rel = 0.8;
  EXPECT_THROW(layout.validate(), InvalidParams);
  layout = HogDepthLayout{};
  layout.block_px = 12;
  EXPECT_THROW(layout.validate(), InvalidParams);
  for (double bad : {-0.1, std::nan("")}) {
    layout = HogDepthLayout{};
    layout.occluder_margin_m = bad;
    EXPECT_THROW(layout.validate(), InvalidParams) << bad;
  }
}

TEST(HogDepthLayout, EqualityComparesEveryField) {
  HogDepthLayout a, b;
  EXPECT_EQ(a, b);
  b.background_margin_m = 0.6;
  EXPECT_NE(a, b);
  b = a;
  b.bins = 12;
  EXPECT_NE(a, b);
  b = a;
  b.occluder_margin_m = 0.0;
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace orient
