#include "orient/sim/depth_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

cv::Mat constant(int w, int h, float z) { return cv::Mat(h, w, CV_32FC1, cv::Scalar(z)); }

TEST(MeasureDepth, ValidFractionAndHistogram) {
  cv::Mat z = constant(100, 80, 1.1f);
  z.colRange(0, 50).setTo(0.f);
  z.at<float>(0, 60) = std::nanf("");
  z.at<float>(1, 60) = 3.3f;
  const DepthStats s = measure_depth(z);
  EXPECT_EQ(s.width, 100);
  EXPECT_EQ(s.height, 80);
  EXPECT_EQ(s.valid, 50U * 80U - 1U);
  EXPECT_NEAR(s.valid_fraction, (50.0 * 80 - 1) / 8000.0, 1e-12);
  ASSERT_EQ(s.bins.size(), 32U);  // 0.25 m bins to 8 m
  EXPECT_DOUBLE_EQ(s.bins[4].z_lo_m, 1.0);
  EXPECT_EQ(s.bins[4].pixels, 50U * 80U - 2U);
  EXPECT_EQ(s.bins[13].pixels, 1U);
  EXPECT_FALSE(s.has_mask);
  EXPECT_TRUE(std::isnan(s.mask_hole_fraction));
}

TEST(MeasureDepth, ShadowBandWidthAndSide) {
  // A wall at 3 m; a block at 1.5 m over columns 50-69 with a 5 px band of no reading on its
  // left and none on its right.
  cv::Mat z = constant(120, 40, 3.0f);
  z.colRange(50, 70).setTo(1.5f);
  z.colRange(45, 50).setTo(0.f);
  const DepthStats s = measure_depth(z);
  EXPECT_EQ(s.band_left.edges, 40U);
  EXPECT_DOUBLE_EQ(s.band_left.with_band_fraction, 1.0);
  EXPECT_DOUBLE_EQ(s.band_left.median_width_px, 5.0);
  EXPECT_DOUBLE_EQ(s.band_left.mean_width_px, 5.0);
  EXPECT_NEAR(s.band_left.median_baseline_m, 5.0 / (525.0 * (1 / 1.5 - 1 / 3.0)), 1e-9);
  EXPECT_EQ(s.band_right.edges, 40U);
  EXPECT_DOUBLE_EQ(s.band_right.with_band_fraction, 0.0);
  EXPECT_DOUBLE_EQ(s.band_right.median_width_px, 0.0);
  EXPECT_TRUE(std::isnan(s.band_right.median_baseline_m));
  EXPECT_EQ(s.person_band_left.edges, 0U);  // no mask

  // With the block as the person, its edges are the person's; the wall's are not.
  cv::Mat mask = cv::Mat::zeros(z.size(), CV_8UC1);
  mask.colRange(50, 70).setTo(255);
  const DepthStats m = measure_depth(z, mask);
  EXPECT_EQ(m.person_band_left.edges, 40U);
  EXPECT_DOUBLE_EQ(m.person_band_left.median_width_px, 5.0);
  EXPECT_EQ(m.person_band_right.edges, 40U);
  mask.setTo(0);
  mask.colRange(0, 45).setTo(255);
  EXPECT_EQ(measure_depth(z, mask).person_band_left.edges, 0U);

  // Holes within one surface and runs longer than max_band_px are no shadow bands.
  cv::Mat flat = constant(120, 40, 2.0f);
  flat.colRange(10, 14).setTo(0.f);
  cv::Mat wide = constant(200, 10, 3.0f);
  wide.colRange(150, 160).setTo(1.0f);
  wide.colRange(60, 150).setTo(0.f);
  EXPECT_EQ(measure_depth(flat).band_left.edges + measure_depth(flat).band_right.edges, 0U);
  const DepthStats w = measure_depth(wide);
  EXPECT_EQ(w.band_left.edges, 0U);
  EXPECT_EQ(w.band_right.edges, 10U);
  EXPECT_TRUE(std::isnan(w.band_left.median_width_px));
}

TEST(MeasureDepth, HolesInsideAndAroundThePersonMask) {
  cv::Mat z = constant(60, 60, 2.0f);
  cv::Mat mask = cv::Mat::zeros(60, 60, CV_8UC1);
  mask(cv::Rect(20, 20, 20, 20)).setTo(255);
  z(cv::Rect(20, 20, 1, 20)).setTo(0.f);  // the mask's first column: 20 holes
  z(cv::Rect(30, 30, 2, 2)).setTo(0.f);   // 4 holes deep inside
  const DepthStats s = measure_depth(z, mask);
  EXPECT_TRUE(s.has_mask);
  EXPECT_NEAR(s.mask_hole_fraction, 24.0 / 400.0, 1e-12);
  // ring_px 3: the inner ring is the mask minus its 14x14 core, the outer one 3 px around it.
  EXPECT_NEAR(s.inner_ring_hole_fraction, 20.0 / (400.0 - 196.0), 1e-12);
  EXPECT_NEAR(s.outer_ring_hole_fraction, 0.0, 1e-12);
  z(cv::Rect(17, 20, 3, 20)).setTo(0.f);  // a 3 px band left of the mask
  EXPECT_NEAR(measure_depth(z, mask).outer_ring_hole_fraction, 60.0 / (676.0 - 400.0), 1e-12);
}

TEST(MeasureDepth, LocalNoiseIsTheResidualOfAPlaneFit) {
  cv::Mat z(210, 280, CV_32FC1), noise(210, 280, CV_32FC1);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.005);
  for (int v = 0; v < z.rows; ++v) {
    for (int u = 0; u < z.cols; ++u) {
      z.at<float>(v, u) = 2.08f + 0.0005f * u - 0.0003f * v + noise.at<float>(v, u);
    }
  }
  const DepthStats s = measure_depth(z);
  const DepthBin& b = s.bins[8];  // 2.0-2.25 m
  EXPECT_EQ(b.noise_patches, 30U * 40U);
  // The median of the patch stds sits slightly below sigma (chi distribution with 46 dof).
  EXPECT_NEAR(b.noise_m, 0.005, 0.0004);
  EXPECT_TRUE(std::isnan(s.bins[3].noise_m));
  // A step inside a patch disqualifies it.
  cv::Mat stepped = constant(14, 7, 2.0f);
  stepped.colRange(3, 14).setTo(2.5f);
  EXPECT_EQ(measure_depth(stepped).bins[8].noise_patches, 0U);
  EXPECT_EQ(measure_depth(stepped).bins[10].noise_patches, 1U);
}

TEST(MeasureDepth, QuantisationStepFromTheUsedLevels) {
  // Rows at 3.000, 3.040, 3.080, ... m: 40 mm levels, 640 pixels each.
  cv::Mat z(30, 640, CV_32FC1);
  for (int v = 0; v < z.rows; ++v) z.row(v).setTo(3.0f + 0.04f * static_cast<float>(v));
  const DepthStats s = measure_depth(z);
  EXPECT_EQ(s.bins[12].levels, 7U);  // 3.00 .. 3.24
  EXPECT_NEAR(s.bins[12].level_step_m, 0.040, 1e-9);
  // A level with too few pixels does not count.
  z.at<float>(0, 0) = 3.011f;
  EXPECT_EQ(measure_depth(z).bins[12].levels, 7U);
  // A gap (a depth no surface is at) is not a step.
  cv::Mat gap(3, 640, CV_32FC1);
  gap.row(0).setTo(3.00f);
  gap.row(1).setTo(3.02f);
  gap.row(2).setTo(3.20f);
  cv::Mat more(1, 640, CV_32FC1, cv::Scalar(3.04f));
  cv::vconcat(gap, more, gap);
  EXPECT_NEAR(measure_depth(gap).bins[12].level_step_m, 0.02, 1e-9);
  EXPECT_TRUE(std::isnan(measure_depth(constant(50, 50, 3.0f)).bins[12].level_step_m));
}

TEST(MeasureDepth, RejectsBadInputAndParams) {
  EXPECT_THROW(measure_depth(cv::Mat()), BadInput);
  EXPECT_THROW(measure_depth(cv::Mat::zeros(10, 10, CV_64FC1)), BadInput);
  EXPECT_THROW(measure_depth(constant(10, 10, 1.f), cv::Mat::zeros(5, 10, CV_8UC1)), BadInput);
  EXPECT_THROW(measure_depth(constant(10, 10, 1.f), cv::Mat::zeros(10, 10, CV_16UC1)), BadInput);
  DepthStatsParams p;
  p.noise_patch_px = 6;
  try {
    measure_depth(constant(10, 10, 1.f), {}, p);
    FAIL() << "even patch accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("noise_patch_px"), std::string::npos);
  }
  p = {};
  p.bin_m = 0.0;
  EXPECT_THROW(measure_depth(constant(10, 10, 1.f), {}, p), InvalidParams);
}

}  // namespace
}  // namespace orient::sim
