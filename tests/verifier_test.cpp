#include "detector/verifier.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "orient/detector.hpp"
#include "orient/error.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {

// Two classes of HOG-sized vectors: each a class centre plus noise, with linear scores that
// overlap (the verifier must use the features, not only the score).
struct Candidates {
  std::vector<std::vector<float>> features;
  std::vector<double> scores;
  std::vector<int> labels;
};

Candidates draw(int per_class, unsigned seed) {
  const std::size_t n = static_cast<std::size_t>(HogDepthLayout{}.feature_size());
  std::mt19937 centres(1);  // the same classes for every draw
  std::uniform_real_distribution<float> u(0.0f, 0.2f);
  std::vector<float> centre[2] = {std::vector<float>(n), std::vector<float>(n)};
  for (auto& c : centre)
    for (float& v : c) v = u(centres);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  std::normal_distribution<double> score(-0.2, 0.4);
  Candidates out;
  for (int k = 0; k < 2 * per_class; ++k) {
    const int label = k % 2 ? 1 : -1;
    std::vector<float> f = centre[label > 0];
    for (float& v : f) v += noise(rng);
    out.features.push_back(std::move(f));
    out.scores.push_back(score(rng));
    out.labels.push_back(label);
  }
  return out;
}

DetectorVerifier fit(const Candidates& c) {
  return detail::fit_verifier(c.features, c.scores, c.labels, {-0.7, 1.5}, {8, 0.05, 10.0});
}

TEST(DetectorVerifier, TellsApartClassesItHasNotSeenTheseSamplesOf) {
  const DetectorVerifier v = fit(draw(40, 1));
  EXPECT_EQ(v.components(), 8u);
  EXPECT_GT(v.support_vectors(), 0u);
  EXPECT_DOUBLE_EQ(v.search().candidate_threshold, -0.7);
  EXPECT_DOUBLE_EQ(v.search().cascade_margin, 1.5);
  const Candidates test = draw(50, 2);
  int right = 0;
  for (std::size_t i = 0; i < test.labels.size(); ++i)
    right += (v.decision(test.features[i], test.scores[i]) > 0.0) == (test.labels[i] > 0);
  EXPECT_GE(right, 95);
}

TEST(DetectorVerifier, RejectsInputsItCannotUse) {
  Candidates c = draw(5, 3);
  const DetectorVerifier v = fit(c);
  EXPECT_THROW(v.decision(std::vector<float>(10, 0.0f), 0.0), InvalidParams);
  c.labels.assign(c.labels.size(), 1);
  EXPECT_THROW(fit(c), InvalidParams);  // one class
  c.scores.pop_back();
  EXPECT_THROW(fit(c), InvalidParams);  // sizes differ
  EXPECT_THROW(DetectorVerifier(nullptr), InvalidParams);
}

class VerifierFile : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return tmp_.file(name); }

  static DetectorModel model(std::optional<DetectorVerifier> v) {
    const HogDepthLayout layout;
    return DetectorModel(layout, std::vector<double>(layout.feature_size(), 0.01), -0.5, {},
                         std::move(v));
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  test_support::TempDir tmp_;
};

TEST_F(VerifierFile, IsSavedWithTheModelAndDecidesIdenticallyAfterLoading) {
  const Candidates c = draw(20, 4);
  model(fit(c)).save(path("v.model"));
  const DetectorModel back = DetectorModel::load(path("v.model"));
  ASSERT_TRUE(back.verifier());
  EXPECT_EQ(back.verifier()->components(), 8u);
  EXPECT_DOUBLE_EQ(back.verifier()->search().candidate_threshold, -0.7);
  const DetectorVerifier original = fit(c);
  for (std::size_t i = 0; i < c.labels.size(); ++i)
    EXPECT_DOUBLE_EQ(back.verifier()->decision(c.features[i], c.scores[i]),
                     original.decision(c.features[i], c.scores[i]));

  model(std::nullopt).save(path("plain.model"));
  EXPECT_FALSE(DetectorModel::load(path("plain.model")).verifier());
  EXPECT_EQ(slurp(path("plain.model")).find("verifier"), std::string::npos);
}

TEST_F(VerifierFile, AShortOrInconsistentVerifierIsBadInputNamingTheFile) {
  model(fit(draw(10, 5))).save(path("v.model"));
  const std::string good = slurp(path("v.model"));
  const auto load_error = [&](const std::string& text) -> std::string {
    std::ofstream(path("bad.model"), std::ios::binary) << text;
    try {
      DetectorModel::load(path("bad.model"));
    } catch (const BadInput& e) {
      EXPECT_EQ(e.file(), path("bad.model"));
      return e.reason();
    }
    return "";
  };
  EXPECT_NE(load_error(good.substr(0, good.size() - 4)), "");  // truncated
  // One support vector more than the section holds.
  const std::size_t at = good.find("\nverifier ");
  const std::size_t end = good.find('\n', at + 1);
  std::istringstream line(good.substr(at + 10, end - at - 10));
  std::string t, m, k, s, rest;
  line >> t >> m >> k >> s;
  std::getline(line, rest);
  std::string more = good;
  more.replace(
      at + 1, end - at - 1,
      "verifier " + t + " " + m + " " + k + " " + std::to_string(std::stoul(s) + 1) + rest);
  EXPECT_NE(load_error(more).find("verifier_svm"), std::string::npos);
  std::string zero = good;
  zero.replace(at + 1, end - at - 1, "verifier " + t + " " + m + " 0 " + s + rest);
  EXPECT_NE(load_error(zero).find("components"), std::string::npos);
}

TEST(DetectorModel, RefusesAVerifierForAnotherFeatureSize) {
  HogDepthLayout other;
  other.window_width_px = 64;
  EXPECT_THROW(DetectorModel(other, std::vector<double>(other.feature_size(), 0.0), 0.0, {},
                             fit(draw(5, 6))),
               InvalidParams);
}

}  // namespace
}  // namespace orient
