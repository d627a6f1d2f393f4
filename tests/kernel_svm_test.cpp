#include "core/kernel_svm.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace orient::detail {
namespace {

std::vector<std::vector<float>> samples(int count, int features, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<std::vector<float>> x(static_cast<std::size_t>(count));
  for (auto& v : x) {
    v.resize(static_cast<std::size_t>(features));
    // Two strong directions and noise.
    const float a = 3.0f * g(rng), b = 2.0f * g(rng);
    for (int j = 0; j < features; ++j)
      v[j] = a * (j % 2 ? 1.0f : -1.0f) + b * (j < 3) + 0.1f * g(rng);
  }
  return x;
}

TEST(FitProjection, FewerSamplesThanFeaturesGiveTheSameComponents) {
  const auto x = samples(12, 40, 1);
  // The Gram path (12 < 40), against the covariance path on the same samples repeated.
  const Projection few = fit_projection(x, 2, false);
  std::vector<std::vector<float>> many;
  for (int k = 0; k < 4; ++k) many.insert(many.end(), x.begin(), x.end());
  const Projection all = fit_projection(many, 2, false);
  ASSERT_EQ(few.basis.rows(), 2);
  ASSERT_EQ(few.basis.cols(), 40);
  for (Eigen::Index k = 0; k < 2; ++k) {
    EXPECT_NEAR(few.basis.row(k).norm(), 1.0f, 1e-4f);
    EXPECT_NEAR(std::abs(few.basis.row(k).dot(all.basis.row(k))), 1.0f, 1e-3f);  // up to sign
  }
  EXPECT_TRUE(few.scale.isOnes());
  EXPECT_TRUE(few.mean.isApprox(all.mean, 1e-5f));
}

TEST(FitProjection, StandardisingDividesByEachFeaturesSpread) {
  auto x = samples(50, 6, 2);
  for (auto& v : x) v[5] *= 100.0f;
  const Projection p = fit_projection(x, 3, true);
  EXPECT_GT(p.scale[5], 50.0f * p.scale[4]);
  // The projection of the mean is the origin.
  std::vector<float> mean(p.mean.data(), p.mean.data() + p.mean.size());
  EXPECT_LT(p.apply(mean).norm(), 1e-4f);
}

}  // namespace
}  // namespace orient::detail
