#include "detector/svm_model.hpp"

#include <gtest/gtest.h>
#include <svm.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>

#include "orient/detector.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

namespace fs = std::filesystem;

class SvmModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("svm_model_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  static DetectorModel random_model(unsigned seed) {
    const HogDepthLayout layout;
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 0.05);
    std::vector<double> w(static_cast<std::size_t>(layout.feature_size()));
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = i % 7 == 3 ? 0.0 : g(rng);  // some zeros
    return DetectorModel(layout, w, -0.3172);
  }

  static std::vector<float> random_features(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 0.25f);
    std::vector<float> f(3168);
    for (float& v : f) v = u(rng);
    return f;
  }

  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void spit(const std::string& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
  }

  // The reason of the BadInput that loading `p` throws ("" when it loads).
  static std::string load_error(const std::string& p) {
    try {
      DetectorModel::load(p);
    } catch (const BadInput& e) {
      EXPECT_EQ(e.file(), p);
      return e.reason();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(SvmModelFile, SaveThenLoadScoresIdentically) {
  const DetectorModel m = random_model(3);
  m.save(path("m.model"));
  const DetectorModel back = DetectorModel::load(path("m.model"));
  EXPECT_EQ(back.layout(), m.layout());
  EXPECT_EQ(back.weights(), m.weights());
  EXPECT_EQ(back.bias(), m.bias());
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const std::vector<float> f = random_features(rng);
    EXPECT_EQ(back.score(f), m.score(f));
  }
  // Saving the loaded model writes the same bytes.
  back.save(path("again.model"));
  EXPECT_EQ(slurp(path("again.model")), slurp(path("m.model")));
}

TEST_F(SvmModelFile, KeepsANonDefaultLayout) {
  HogDepthLayout layout;
  layout.window_width_px = 64;
  layout.window_height_px = 128;
  layout.depth_gain_per_m = 123.25;
  layout.reference_top_rel = 0.3;
  const DetectorModel m(layout, std::vector<double>(layout.feature_size(), 0.01), 0.5);
  m.save(path("m.model"));
  EXPECT_EQ(DetectorModel::load(path("m.model")).layout(), layout);
}

TEST_F(SvmModelFile, AFileWithoutTheOccluderMarginLoadsWithItOff) {
  HogDepthLayout layout;
  layout.occluder_margin_m = 0.75;
  DetectorModel(layout, std::vector<double>(layout.feature_size(), 0.01), 0.5)
      .save(path("on.model"));
  EXPECT_EQ(DetectorModel::load(path("on.model")).layout(), layout);
  // A model saved before the margin existed (or with it off) has no line for it.
  layout.occluder_margin_m = 0.0;
  DetectorModel(layout, std::vector<double>(layout.feature_size(), 0.01), 0.5)
      .save(path("off.model"));
  EXPECT_EQ(slurp(path("off.model")).find("occluder_margin_m"), std::string::npos);
  EXPECT_EQ(DetectorModel::load(path("off.model")).layout(), layout);
}

TEST_F(SvmModelFile, ThePayloadIsLibsvmsOwnModel) {
  const DetectorModel m = random_model(11);
  m.save(path("m.model"));
  const std::string all = slurp(path("m.model"));
  const std::size_t at = all.find("\nlibsvm\n");
  ASSERT_NE(at, std::string::npos);
  spit(path("payload.txt"), all.substr(at + 8));
  svm_model* lib = svm_load_model(path("payload.txt").c_str());
  ASSERT_NE(lib, nullptr);
  std::mt19937 rng(2);
  for (int k = 0; k < 10; ++k) {
    const std::vector<float> f = random_features(rng);
    std::vector<svm_node> x;
    for (std::size_t i = 0; i < f.size(); ++i) x.push_back({static_cast<int>(i + 1), f[i]});
    x.push_back({-1, 0.0});
    double dec = 0.0;
    svm_predict_values(lib, x.data(), &dec);
    EXPECT_NEAR(dec, m.score(f), 1e-9);
  }
  svm_free_and_destroy_model(&lib);
}

// FNV-1a 64, as the file header states it.
std::string fnv_hex(const std::string& s) {
  unsigned long long h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", h);
  return buf;
}

// An orient model file around a libsvm payload: the header of a saved model with the payload's
// size and checksum.
std::string wrap_payload(const std::string& header_file, const std::string& payload) {
  std::ifstream in(header_file, std::ios::binary);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("payload_bytes", 0) == 0)
      line = "payload_bytes " + std::to_string(payload.size());
    if (line.rfind("payload_fnv1a64", 0) == 0) line = "payload_fnv1a64 " + fnv_hex(payload);
    out += line + "\n";
    if (line == "libsvm") break;
  }
  return out + payload + "payload_bytes 0\npayload_fnv1a64 " + fnv_hex("") + "\nbox_regression\n";
}

TEST_F(SvmModelFile, LoadCollapsesALibsvmModelWithManySupportVectors) {
  // A linear C-SVC trained by libsvm itself on random points labelled by a random hyperplane.
  std::mt19937 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  const int dim = 3168, n = 60;
  std::vector<double> truth(dim);
  for (double& t : truth) t = g(rng);
  std::vector<std::vector<svm_node>> rows(n);
  std::vector<double> y(n);
  std::vector<svm_node*> x(n);
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int j = 0; j < dim; j += 37) {
      const double v = static_cast<float>(g(rng));
      rows[i].push_back({j + 1, v});
      s += v * truth[j];
    }
    rows[i].push_back({-1, 0.0});
    y[i] = s > 0 ? 1.0 : -1.0;
    x[i] = rows[i].data();
  }
  svm_problem prob{n, y.data(), x.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = LINEAR;
  param.cache_size = 10;
  param.eps = 1e-3;
  param.C = 1.0;
  svm_set_print_string_function([](const char*) {});
  svm_model* lib = svm_train(&prob, &param);
  ASSERT_NE(lib, nullptr);
  ASSERT_GT(lib->l, 1);
  ASSERT_EQ(svm_save_model(path("lib.txt").c_str(), lib), 0);
  svm_free_and_destroy_model(&lib);
  const std::string payload = slurp(path("lib.txt"));
  // The same coefficients with the labels listed the other way round are the opposite
  // classifier: libsvm's decision value is then for -1, and the loader must flip its sign to
  // keep "> 0 = person".
  std::string swapped = payload;
  const std::size_t at = swapped.find("label 1 -1");
  ASSERT_NE(at, std::string::npos);
  swapped.replace(at, 10, "label -1 1");
  spit(path("swapped.txt"), swapped);

  random_model(1).save(path("template.model"));
  spit(path("many.model"), wrap_payload(path("template.model"), payload));
  spit(path("swapped.model"), wrap_payload(path("template.model"), swapped));
  const DetectorModel m = DetectorModel::load(path("many.model"));
  const DetectorModel flipped = DetectorModel::load(path("swapped.model"));
  svm_model* plain = svm_load_model(path("lib.txt").c_str());
  svm_model* other = svm_load_model(path("swapped.txt").c_str());
  ASSERT_TRUE(plain && other);

  for (int i = 0; i < n; ++i) {
    std::vector<float> f(dim, 0.0f);
    for (const svm_node* p = rows[i].data(); p->index != -1; ++p)
      f[p->index - 1] = static_cast<float>(p->value);
    double dec = 0.0, dec_swapped = 0.0;
    svm_predict_values(plain, rows[i].data(), &dec);
    svm_predict_values(other, rows[i].data(), &dec_swapped);
    const double tol = 1e-6 * (1.0 + std::abs(dec));
    EXPECT_NEAR(m.score(f), dec, tol);
    EXPECT_NEAR(flipped.score(f), -dec_swapped, tol);
    EXPECT_NEAR(flipped.score(f), -m.score(f), tol);
    EXPECT_EQ(m.score(f) > 0.0, y[i] > 0.0) << "a separable set is classified right";
  }
  svm_free_and_destroy_model(&plain);
  svm_free_and_destroy_model(&other);
}

TEST_F(SvmModelFile, CorruptTruncatedWrongMagicOrVersionAreBadInput) {
  random_model(4).save(path("m.model"));
  const std::string good = slurp(path("m.model"));
  ASSERT_EQ(load_error(path("m.model")), "");

  std::string corrupt = good;
  const std::size_t digit = corrupt.find_first_of("123456789", good.find("\nlibsvm\n") + 200);
  corrupt[digit] = corrupt[digit] == '9' ? '8' : static_cast<char>(corrupt[digit] + 1);
  spit(path("corrupt.model"), corrupt);
  EXPECT_NE(load_error(path("corrupt.model")).find("checksum"), std::string::npos);

  for (std::size_t cut : {std::size_t{0}, std::size_t{10}, std::size_t{40},
                          good.find("\nlibsvm\n") + 3, good.size() / 2, good.size() - 1}) {
    spit(path("cut.model"), good.substr(0, cut));
    EXPECT_NE(load_error(path("cut.model")), "") << "cut at " << cut;
  }
  spit(path("cut.model"), good.substr(0, good.size() - 20));
  EXPECT_NE(load_error(path("cut.model")).find("truncated"), std::string::npos);

  spit(path("magic.model"), "svm_type c_svc\n" + good.substr(good.find('\n') + 1));
  EXPECT_NE(load_error(path("magic.model")).find("not an orient detector model"),
            std::string::npos);

  std::string v1 = good;  // before the box regression
  v1.replace(v1.find("version 2"), 9, "version 1");
  spit(path("v1.model"), v1);
  EXPECT_NE(load_error(path("v1.model")).find("version 1"), std::string::npos);

  std::string bad_layout = good;
  bad_layout.replace(bad_layout.find("cell 8"), 6, "cell 7");
  spit(path("layout.model"), bad_layout);
  EXPECT_NE(load_error(path("layout.model")).find("layout"), std::string::npos);

  spit(path("extra.model"), good + "trailing");
  EXPECT_NE(load_error(path("extra.model")).find("trailing"), std::string::npos);

  EXPECT_NE(load_error(path("missing.model")).find("cannot open"), std::string::npos);
}

TEST_F(SvmModelFile, KeepsTheBoxRegressionExactlyAndChecksItsSize) {
  const DetectorModel plain = random_model(6);
  std::mt19937 rng(6);
  std::normal_distribution<double> g(0.0, 0.01);
  BoxRegression r;
  r.weights.resize(4 * (plain.weights().size() + 1));
  for (double& v : r.weights) v = g(rng);
  const DetectorModel model(plain.layout(), plain.weights(), plain.bias(), r);
  model.save(path("m.model"));
  const DetectorModel back = DetectorModel::load(path("m.model"));
  EXPECT_EQ(back.box_regression().weights, r.weights);
  EXPECT_TRUE(DetectorModel::load([&] {
                plain.save(path("plain.model"));
                return path("plain.model");
              }())
                  .box_regression()
                  .empty());

  // One number short: the section no longer holds 4 rows.
  const std::string good = slurp(path("m.model"));
  const std::size_t last = good.rfind(' ');
  std::string cut = good.substr(0, last) + "\n";
  const std::size_t section = cut.find("\nbox_regression\n");
  const std::size_t bytes_line = cut.rfind("payload_bytes", section);
  const std::string old_bytes = cut.substr(bytes_line, cut.find('\n', bytes_line) - bytes_line);
  const std::size_t payload = cut.size() - section - std::string("\nbox_regression\n").size();
  cut.replace(bytes_line, old_bytes.size(), "payload_bytes " + std::to_string(payload));
  spit(path("short.model"), cut);
  EXPECT_NE(load_error(path("short.model")), "");

  r.weights.pop_back();
  EXPECT_THROW(DetectorModel(plain.layout(), plain.weights(), plain.bias(), r), InvalidParams);
}

TEST(BoxRegression, MovesAndScalesTheBoxAndClampsTheCorrection) {
  const std::vector<float> f = {1.0f, 2.0f};
  BoxRegression r;
  // dx = 0.1 (constant), dy = 0.05 * f0, dw = log 1.2 (constant), dh = 10 * f1 (clamped).
  r.weights = {0, 0, 0.1, 0.05, 0, 0, 0, 0, std::log(1.2), 0, 10, 0};
  const Box b{100, 50, 40, 80};
  const Box out = r.apply(f, b);
  EXPECT_NEAR(out.cx(), 120 + 0.1 * 40, 1e-9);
  EXPECT_NEAR(out.y, 50 + 0.05 * 80, 1e-9);
  EXPECT_NEAR(out.w, 48, 1e-9);
  EXPECT_NEAR(out.h, 80 * std::exp(BoxRegression::max_correction), 1e-9);
  const auto t = BoxRegression::targets(b, out);
  EXPECT_NEAR(t[0], 0.1, 1e-12);
  EXPECT_NEAR(t[2], std::log(1.2), 1e-12);
  EXPECT_EQ(BoxRegression{}.apply(f, b).w, b.w);
  EXPECT_THROW(r.apply({1.0f}, b), InvalidParams);
}

TEST_F(SvmModelFile, SavingWhereNothingCanBeWrittenIsBadInput) {
  EXPECT_THROW(random_model(1).save(path("no/such/dir/m.model")), BadInput);
}

TEST(DetectorModel, RejectsWeightsThatDoNotFitTheLayout) {
  const HogDepthLayout layout;
  EXPECT_THROW(DetectorModel(layout, std::vector<double>(100, 0.0), 0.0), InvalidParams);
  std::vector<double> w(3168, 0.0);
  w[5] = std::nan("");
  EXPECT_THROW(DetectorModel(layout, w, 0.0), InvalidParams);
  const DetectorModel m(layout, std::vector<double>(3168, 0.5), 1.0);
  EXPECT_THROW(m.score(std::vector<float>(10, 0.0f)), InvalidParams);
  EXPECT_DOUBLE_EQ(m.score(std::vector<float>(3168, 1.0f)), 1.0 + 0.5 * 3168);
}

TEST(DetectorModel, RoundsWeightsToTheFilesPrecision) {
  std::vector<double> w(3168, 0.0);
  w[0] = 0.123456789123;
  const DetectorModel m(HogDepthLayout{}, w, 0.0);
  EXPECT_EQ(m.weights()[0], 0.12345679);
}

}  // namespace
}  // namespace orient

namespace orient {
namespace {

TEST(TrainLinearSvm, FindsTheSameClassifierAsLibsvm) {
  // Noisy, overlapping classes: the C-SVC's solution depends on C, and liblinear's dual
  // coordinate descent must land where libsvm's SMO does. The classes are balanced, so the
  // one difference, liblinear's regularised bias, moves the solution only slightly.
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const int dim = 40, n = 400;
  std::vector<std::vector<float>> features(n, std::vector<float>(dim));
  std::vector<int> labels(n);
  std::vector<std::vector<svm_node>> rows(n);
  std::vector<svm_node*> x(n);
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) {
    labels[i] = i % 2 ? 1 : -1;
    y[i] = labels[i];
    for (int j = 0; j < dim; ++j) {
      features[i][j] = static_cast<float>(g(rng) + (j < 5 ? 0.6 * labels[i] : 0.0));
      rows[i].push_back({j + 1, features[i][j]});
    }
    rows[i].push_back({-1, 0.0});
    x[i] = rows[i].data();
  }
  const detail::LinearSvm ours = detail::train_linear_svm(features, labels, {1.0, 1e-4});

  svm_problem prob{n, y.data(), x.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = LINEAR;
  param.cache_size = 10;
  param.eps = 1e-5;
  param.C = 1.0;
  svm_set_print_string_function([](const char*) {});
  svm_model* lib = svm_train(&prob, &param);
  ASSERT_NE(lib, nullptr);
  const double sign = lib->label[0] == 1 ? 1.0 : -1.0;
  std::vector<double> w(dim, 0.0);
  for (int i = 0; i < lib->l; ++i)
    for (const svm_node* p = lib->SV[i]; p->index != -1; ++p)
      w[p->index - 1] += sign * lib->sv_coef[0][i] * p->value;
  double dot = 0.0, n_ours = 0.0, n_lib = 0.0;
  for (int j = 0; j < dim; ++j) {
    dot += ours.weights[j] * w[j];
    n_ours += ours.weights[j] * ours.weights[j];
    n_lib += w[j] * w[j];
  }
  EXPECT_GT(dot / std::sqrt(n_ours * n_lib), 0.995) << "the same direction";
  EXPECT_NEAR(std::sqrt(n_ours / n_lib), 1.0, 0.05) << "the same margin";
  EXPECT_NEAR(ours.bias, -sign * lib->rho[0], 0.05);
  int agree = 0;
  for (int i = 0; i < n; ++i) {
    double mine = ours.bias, theirs = 0.0;
    for (int j = 0; j < dim; ++j) mine += ours.weights[j] * features[i][j];
    svm_predict_values(lib, rows[i].data(), &theirs);
    agree += (mine > 0) == (sign * theirs > 0);
  }
  EXPECT_GE(agree, n - 4);
  EXPECT_NEAR(ours.support_vectors, lib->l, 0.2 * lib->l) << "libsvm also counts some just outside";
  svm_free_and_destroy_model(&lib);
}

}  // namespace
}  // namespace orient
