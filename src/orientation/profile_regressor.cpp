// ProfileRegressor: the 000 document's linear SVM / SVR on the three depth profiles, and its
// model file (orient header + libsvm payload).
#include "orient/profile_regressor.hpp"

#include <svm.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "../core/model_file.hpp"
#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

using detail::ModelFileReader;
using detail::ModelFileWriter;
using Method = ProfileRegressorParams::Method;

constexpr const char* kMagic = "orient-orientation-profile";
constexpr int kFormatVersion = 1;

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("ProfileRegressorParams.") + field + " " + why);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// libsvm's sparse form of a feature vector: 1-based indices, zeros left out, -1 terminated.
std::vector<svm_node> nodes(const std::vector<float>& f) {
  std::vector<svm_node> x;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f[i] != 0.0f) x.push_back({static_cast<int>(i) + 1, static_cast<double>(f[i])});
  x.push_back({-1, 0.0});
  return x;
}

// alpha from the model's output: the class's angle, or the regressed degrees wrapped.
double predict_deg(const svm_model& model, Method method, const std::vector<float>& f) {
  const double y = svm_predict(&model, nodes(f).data());
  return method == Method::svc12 ? class_angle_deg(static_cast<int>(std::lround(y))) : wrap_deg(y);
}

class ProfileRegressorImpl final : public ProfileRegressor {
 public:
  ProfileRegressorImpl(const ProfileRegressorParams& params, detail::SvmModelPtr model,
                       double std_deg, std::size_t samples)
      : params_(params),
        extractor_(ContourExtractor::create(params.contours)),
        model_(std::move(model)),
        std_deg_(std_deg),
        samples_(samples) {}

  std::optional<OrientationEstimate> estimate(const DepthFrame& frame, const Camera& camera,
                                              const Box& box) const override {
    const std::optional<std::vector<float>> f = extractor_->extract(frame, camera, box);
    if (!f) return std::nullopt;
    OrientationEstimate e;
    e.orientation_deg = predict_deg(*model_, params_.method, *f);
    e.truncated = truncated_view(frame, box);
    e.std_deg = std_deg_ * (e.truncated ? params_.truncated_std_factor : 1.0);
    return e;
  }

  std::string name() const override { return "profile-" + to_string(params_.method); }

  void save(const std::string& path) const override {
    const ContourExtractorParams& c = params_.contours;
    const PositionParams& p = c.position;
    ModelFileWriter w(kMagic, kFormatVersion);
    w.header("method", to_string(params_.method))
        .header("c", params_.c)
        .header("svr_epsilon", params_.svr_epsilon)
        .header("std_deg", std_deg_)
        .header("truncated_std_factor", params_.truncated_std_factor)
        .header("training_samples", samples_)
        .header("lines", c.line_heights_rel.size());
    for (double h : c.line_heights_rel) w.header("line_height_rel", h);
    w.header("samples_per_line", c.samples_per_line)
        .header("min_line_pixels", c.min_line_pixels)
        .header("band_m", c.band_front_m, c.band_behind_m)
        .header("value_unit_m", c.value_unit_m)
        .header("append_widths_m", c.append_widths_m ? 1 : 0)
        .header("torso_region", p.torso_left_rel, p.torso_right_rel, p.torso_top_rel,
                p.torso_bottom_rel)
        .header("torso_centre_rel", p.torso_centre_rel)
        .header("front_quantile", p.front_quantile)
        .header("background_margin_m", p.background_margin_m)
        .header("body_half_m", p.body_half_width_m, p.body_half_depth_m)
        .header("min_valid_pixels", p.min_valid_pixels)
        .header("feature_size", c.feature_size())
        .section("libsvm", detail::svm_model_text(*model_, path))
        .save(path);
  }

  const ProfileRegressorParams& params() const override { return params_; }
  double std_deg() const override { return std_deg_; }
  std::size_t training_samples() const override { return samples_; }

 private:
  ProfileRegressorParams params_;
  std::unique_ptr<ContourExtractor> extractor_;
  detail::SvmModelPtr model_;
  double std_deg_;
  std::size_t samples_;
};

Method parse_method(const std::string& name, const ModelFileReader& file) {
  if (name == "svc12") return Method::svc12;
  if (name == "svr") return Method::svr;
  file.fail("unknown method '" + name + "' (svc12 or svr)");
}

// Throws unless `model` is what a `method` model over `features` features must be.
void check_payload(const svm_model& model, Method method, int features,
                   const ModelFileReader& file) {
  if (model.param.kernel_type != LINEAR) file.fail("the libsvm payload is not a linear model");
  if (method == Method::svr) {
    if (svm_get_svm_type(&model) != EPSILON_SVR)
      file.fail("the libsvm payload is not an epsilon-SVR (method svr)");
  } else {
    if (svm_get_svm_type(&model) != C_SVC) file.fail("the libsvm payload is not a C-SVC (svc12)");
    for (int k = 0; k < model.nr_class; ++k)
      if (model.label[k] < 0 || model.label[k] >= kNumOrientationClasses)
        file.fail("the libsvm payload has class label " + std::to_string(model.label[k]) +
                  " outside 0.." + std::to_string(kNumOrientationClasses - 1));
  }
  for (int i = 0; i < model.l; ++i)
    for (const svm_node* n = model.SV[i]; n->index != -1; ++n)
      if (n->index < 1 || n->index > features)
        file.fail("the libsvm payload has feature index " + std::to_string(n->index) +
                  " outside 1.." + std::to_string(features));
}

}  // namespace

std::string to_string(ProfileRegressorParams::Method method) {
  return method == Method::svc12 ? "svc12" : "svr";
}

void ProfileRegressorParams::validate() const {
  contours.validate();
  require(method == Method::svc12 || method == Method::svr, "method", "must be svc12 or svr");
  require(positive(c), "c", "must be positive");
  require(std::isfinite(svr_epsilon) && svr_epsilon >= 0.0, "svr_epsilon", "must be >= 0 degrees");
  require(positive(svc12_std_deg), "svc12_std_deg", "must be positive degrees");
  require(std::isfinite(truncated_std_factor) && truncated_std_factor >= 1.0,
          "truncated_std_factor", "must be >= 1");
}

std::unique_ptr<ProfileRegressor> ProfileRegressor::train(
    const ProfileRegressorParams& params, std::size_t frame_count,
    const OrientationFrameLoader& load, const OrientationTrainingProgress& progress) {
  params.validate();
  const auto extractor = ContourExtractor::create(params.contours);
  std::vector<std::vector<float>> features;
  std::vector<double> alphas;
  for (std::size_t i = 0; i < frame_count; ++i) {
    const OrientationTrainingFrame t = load(i);
    const std::string source = "training frame " + std::to_string(i);
    if (t.boxes.size() != t.orientations_deg.size())
      throw BadInput(source, std::to_string(t.boxes.size()) + " boxes but " +
                                 std::to_string(t.orientations_deg.size()) + " orientations");
    for (std::size_t k = 0; k < t.boxes.size(); ++k) {
      std::optional<std::vector<float>> f;
      try {
        f = extractor->extract(t.frame, t.camera, t.boxes[k]);
      } catch (const BadInput& e) {
        throw BadInput(source, e.what());
      }
      if (!f) continue;
      features.push_back(std::move(*f));
      alphas.push_back(wrap_deg(t.orientations_deg[k]));
    }
    if (progress) progress(i + 1, frame_count);
  }
  if (features.size() < 2)
    throw InvalidParams("ProfileRegressor::train: " + std::to_string(features.size()) +
                        " boxes gave profiles, at least 2 needed");

  // svc12 learns the class index (orientation_class), svr the raw degrees (Table 4).
  std::vector<double> targets;
  for (double a : alphas)
    targets.push_back(params.method == Method::svc12 ? orientation_class(a) : a);
  if (params.method == Method::svc12 && std::set<double>(targets.begin(), targets.end()).size() < 2)
    throw InvalidParams("ProfileRegressor::train: every training box is in one orientation class");

  std::vector<std::vector<svm_node>> x;
  std::vector<svm_node*> rows;
  for (const auto& f : features) x.push_back(nodes(f));
  for (auto& row : x) rows.push_back(row.data());
  svm_problem problem{};
  problem.l = static_cast<int>(rows.size());
  problem.y = targets.data();
  problem.x = rows.data();
  svm_parameter param{};
  param.svm_type = params.method == Method::svc12 ? C_SVC : EPSILON_SVR;
  param.kernel_type = LINEAR;
  param.C = params.c;
  param.p = params.svr_epsilon;
  param.eps = 1e-3;  // libsvm's default stopping tolerance
  param.cache_size = 100;
  param.shrinking = 1;
  if (progress) progress(frame_count, frame_count);
  // Through libsvm's text, so the model owns its support vectors and a saved and re-loaded
  // model predicts exactly as this one.
  const detail::SvmModelPtr trained = detail::svm_train_checked(problem, param);
  detail::SvmModelPtr model = detail::svm_model_from_text(
      detail::svm_model_text(*trained, "trained model"), "trained model");

  double std_deg = params.svc12_std_deg;
  if (params.method == Method::svr) {
    double sum_sq = 0.0;
    for (std::size_t i = 0; i < features.size(); ++i)
      sum_sq +=
          std::pow(abs_diff_deg(predict_deg(*model, params.method, features[i]), alphas[i]), 2);
    std_deg = std::max(1.0, std::sqrt(sum_sq / static_cast<double>(features.size())));
  }
  return std::make_unique<ProfileRegressorImpl>(params, std::move(model), std_deg, features.size());
}

std::unique_ptr<ProfileRegressor> ProfileRegressor::load(const std::string& path) {
  ModelFileReader r(path, kMagic, "an orient profile orientation model", kFormatVersion);
  ProfileRegressorParams params;
  ContourExtractorParams& c = params.contours;
  PositionParams& p = c.position;
  std::string method;
  double std_deg = 0.0;
  std::size_t samples = 0, lines = 0;
  int append_widths = 0, feature_size = 0;
  r.values("method", method);
  params.method = parse_method(method, r);
  r.values("c", params.c);
  r.values("svr_epsilon", params.svr_epsilon);
  r.values("std_deg", std_deg);
  r.values("truncated_std_factor", params.truncated_std_factor);
  r.values("training_samples", samples);
  r.values("lines", lines);
  if (lines < 1 || lines > 1000) r.fail("implausible line count " + std::to_string(lines));
  c.line_heights_rel.resize(lines);
  for (double& h : c.line_heights_rel) r.values("line_height_rel", h);
  r.values("samples_per_line", c.samples_per_line);
  r.values("min_line_pixels", c.min_line_pixels);
  r.values("band_m", c.band_front_m, c.band_behind_m);
  r.values("value_unit_m", c.value_unit_m);
  r.values("append_widths_m", append_widths);
  c.append_widths_m = append_widths != 0;
  r.values("torso_region", p.torso_left_rel, p.torso_right_rel, p.torso_top_rel,
           p.torso_bottom_rel);
  r.values("torso_centre_rel", p.torso_centre_rel);
  r.values("front_quantile", p.front_quantile);
  r.values("background_margin_m", p.background_margin_m);
  r.values("body_half_m", p.body_half_width_m, p.body_half_depth_m);
  r.values("min_valid_pixels", p.min_valid_pixels);
  r.values("feature_size", feature_size);
  if (params.method == Method::svc12) params.svc12_std_deg = std_deg;
  try {
    params.validate();
  } catch (const InvalidParams& e) {
    r.fail(std::string("invalid parameters: ") + e.what());
  }
  if (!positive(std_deg)) r.fail("std_deg must be positive");
  if (feature_size != c.feature_size())
    r.fail("feature_size " + std::to_string(feature_size) + " does not match the parameters' " +
           std::to_string(c.feature_size()));
  detail::SvmModelPtr model = detail::svm_model_from_text(r.section("libsvm"), path);
  r.finish();
  check_payload(*model, params.method, feature_size, r);
  return std::make_unique<ProfileRegressorImpl>(params, std::move(model), std_deg, samples);
}

}  // namespace orient
