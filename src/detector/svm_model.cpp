// DetectorModel: w and b of a linear SVM, its model file (orient header + libsvm payload), and
// the trainer behind it (liblinear's dual coordinate descent for the same C-SVC).
#include "svm_model.hpp"

#include <linear.h>
#include <svm.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <locale>
#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "../core/model_file.hpp"
#include "orient/detector.hpp"
#include "orient/error.hpp"
#include "verifier.hpp"

namespace orient {
namespace {

using detail::ModelFileReader;
using detail::ModelFileWriter;

constexpr const char* kMagic = "orient-detector";
constexpr int kFormatVersion = 2;  // 2: the box_regression section

// w and b of a two-class linear libsvm model, oriented so that w.x + b > 0 means label +1.
std::pair<std::vector<double>, double> collapse(const svm_model& m, int dimension,
                                                const std::string& source) {
  std::vector<double> w(static_cast<std::size_t>(dimension), 0.0);
  for (int i = 0; i < m.l; ++i)
    for (const svm_node* p = m.SV[i]; p->index != -1; ++p) {
      if (p->index < 1 || p->index > dimension)
        throw BadInput(source, "libsvm payload has feature index " + std::to_string(p->index) +
                                   " outside 1.." + std::to_string(dimension));
      w[static_cast<std::size_t>(p->index - 1)] += m.sv_coef[0][i] * p->value;
    }
  double b = -m.rho[0];
  if (m.label[0] != 1) {  // libsvm's first label is the first class it saw in training
    for (double& v : w) v = -v;
    b = -b;
  }
  return {std::move(w), b};
}

}  // namespace

Box BoxRegression::apply(const std::vector<float>& features, const Box& box) const {
  if (empty()) return box;
  const std::size_t n = features.size() + 1;
  if (weights.size() != 4 * n)
    throw InvalidParams("BoxRegression::apply: " + std::to_string(features.size()) +
                        " features for rows of " + std::to_string(weights.size() / 4));
  std::array<double, 4> t{};
  for (std::size_t k = 0; k < 4; ++k) {
    const double* row = weights.data() + k * n;
    double v = row[n - 1];
    for (std::size_t i = 0; i + 1 < n; ++i) v += row[i] * features[i];
    t[k] = std::clamp(v, -max_correction, max_correction);
  }
  const double w = box.w * std::exp(t[2]), h = box.h * std::exp(t[3]);
  return {box.cx() + t[0] * box.w - 0.5 * w, box.y + t[1] * box.h, w, h};
}

std::array<double, 4> BoxRegression::targets(const Box& from, const Box& to) {
  return {(to.cx() - from.cx()) / from.w, (to.y - from.y) / from.h, std::log(to.w / from.w),
          std::log(to.h / from.h)};
}

DetectorModel::DetectorModel(const HogDepthLayout& layout, std::vector<double> weights, double bias,
                             BoxRegression box_regression, std::optional<DetectorVerifier> verifier)
    : layout_(layout),
      weights_(std::move(weights)),
      bias_(bias),
      box_regression_(std::move(box_regression)),
      verifier_(std::move(verifier)) {
  layout_.validate();
  if (static_cast<int>(weights_.size()) != layout_.feature_size())
    throw InvalidParams("DetectorModel: " + std::to_string(weights_.size()) +
                        " weights for a layout of " + std::to_string(layout_.feature_size()) +
                        " features");
  if (!std::isfinite(bias_)) throw InvalidParams("DetectorModel: bias is not finite");
  for (double& w : weights_) {
    if (!std::isfinite(w)) throw InvalidParams("DetectorModel: a weight is not finite");
    w = detail::round_to_svm_precision(w);
  }
  const std::size_t rows = box_regression_.weights.size();
  if (rows != 0 && rows != 4 * (weights_.size() + 1))
    throw InvalidParams("DetectorModel: " + std::to_string(rows) +
                        " box regression weights for 4 rows of " +
                        std::to_string(weights_.size() + 1));
  for (double v : box_regression_.weights)
    if (!std::isfinite(v))
      throw InvalidParams("DetectorModel: a box regression weight is not finite");
  if (verifier_ && verifier_->data().projection.basis.cols() != layout_.feature_size())
    throw InvalidParams("DetectorModel: the verifier is for " +
                        std::to_string(verifier_->data().projection.basis.cols()) +
                        " features, the layout has " + std::to_string(layout_.feature_size()));
}

double DetectorModel::score(const std::vector<float>& features) const {
  if (features.size() != weights_.size())
    throw InvalidParams("DetectorModel::score: " + std::to_string(features.size()) +
                        " features for a model of " + std::to_string(weights_.size()));
  double s = bias_;
  for (std::size_t i = 0; i < weights_.size(); ++i) s += weights_[i] * features[i];
  return s;
}

void DetectorModel::save(const std::string& path) const {
  // The collapsed model as libsvm sees it: one support vector w (its non-zero entries,
  // 1-based indices), coefficient 1, rho = -b; labels +1 then -1.
  std::vector<svm_node> sv;
  for (std::size_t i = 0; i < weights_.size(); ++i)
    if (weights_[i] != 0.0) sv.push_back({static_cast<int>(i + 1), weights_[i]});
  sv.push_back({-1, 0.0});
  svm_node* sv_rows[] = {sv.data()};
  double coef[] = {1.0};
  double* coef_rows[] = {coef};
  double rho[] = {-bias_};
  int labels[] = {1, -1};
  int counts[] = {1, 0};
  svm_model m{};
  m.param.svm_type = C_SVC;
  m.param.kernel_type = LINEAR;
  m.nr_class = 2;
  m.l = 1;
  m.SV = sv_rows;
  m.sv_coef = coef_rows;
  m.rho = rho;
  m.label = labels;
  m.nSV = counts;

  ModelFileWriter w(kMagic, kFormatVersion);
  detail::write_layout(w, layout_);
  // Only with a verifier, so that files of models without one stay as they were.
  if (verifier_) detail::write_verifier_header(w, *verifier_);
  std::string boxes;
  const std::size_t n = weights_.size() + 1;
  for (std::size_t i = 0; i < box_regression_.weights.size(); ++i)
    boxes += detail::exact_text(box_regression_.weights[i]) + ((i + 1) % n ? ' ' : '\n');
  w.section("libsvm", detail::svm_model_text(m, path)).section("box_regression", boxes);
  if (verifier_) detail::write_verifier_sections(w, *verifier_);
  w.save(path);
}

DetectorModel DetectorModel::load(const std::string& path) {
  ModelFileReader r(path, kMagic, "an orient detector model", kFormatVersion);
  HogDepthLayout layout;
  detail::read_layout(r, layout);
  try {
    layout.validate();
  } catch (const InvalidParams& e) {
    r.fail(std::string("feature layout: ") + e.what());
  }
  detail::VerifierHeader verifier_header;
  const bool has_verifier = detail::read_verifier_header(r, verifier_header);
  const detail::SvmModelPtr m = detail::svm_model_from_text(r.section("libsvm"), path);
  const std::string boxes(r.section("box_regression"));
  std::optional<DetectorVerifier> verifier;
  if (has_verifier)
    verifier = detail::read_verifier_sections(r, verifier_header,
                                              static_cast<std::size_t>(layout.feature_size()));
  r.finish();
  if (svm_get_svm_type(m.get()) != C_SVC || m->param.kernel_type != LINEAR ||
      svm_get_nr_class(m.get()) != 2 || !m->label)
    throw BadInput(path, "the payload is not a two-class linear C-SVC");
  if (!((m->label[0] == 1 && m->label[1] == -1) || (m->label[0] == -1 && m->label[1] == 1)))
    throw BadInput(path, "the payload's labels must be +1 (person) and -1");
  auto [w, b] = collapse(*m, layout.feature_size(), path);
  BoxRegression regression;
  std::istringstream in(boxes);
  in.imbue(std::locale::classic());
  for (double v; in >> v;) regression.weights.push_back(v);
  const std::size_t expected = 4 * (w.size() + 1);
  if (!in.eof() || (!regression.empty() && regression.weights.size() != expected))
    throw BadInput(path, "box_regression section: expected 4 rows of " +
                             std::to_string(w.size() + 1) + " numbers");
  try {
    return DetectorModel(layout, std::move(w), b, std::move(regression), std::move(verifier));
  } catch (const InvalidParams& e) {
    throw BadInput(path, e.what());
  }
}

namespace detail {

void write_layout(ModelFileWriter& w, const HogDepthLayout& l) {
  w.header("window", l.window_width_px, l.window_height_px)
      .header("cell", l.cell_px)
      .header("block", l.block_px)
      .header("stride", l.block_stride_px)
      .header("bins", l.bins)
      .header("depth_gain_per_m", l.depth_gain_per_m)
      .header("background_margin_m", l.background_margin_m)
      .header("reference_region", l.reference_left_rel, l.reference_right_rel, l.reference_top_rel,
              l.reference_bottom_rel);
  // Only when on, so that files of layouts without it stay as they were.
  if (l.occluder_margin_m > 0.0) w.header("occluder_margin_m", l.occluder_margin_m);
}

void read_layout(ModelFileReader& r, HogDepthLayout& l) {
  r.values("window", l.window_width_px, l.window_height_px);
  r.values("cell", l.cell_px);
  r.values("block", l.block_px);
  r.values("stride", l.block_stride_px);
  r.values("bins", l.bins);
  r.values("depth_gain_per_m", l.depth_gain_per_m);
  r.values("background_margin_m", l.background_margin_m);
  r.values("reference_region", l.reference_left_rel, l.reference_right_rel, l.reference_top_rel,
           l.reference_bottom_rel);
  if (!r.optional_values("occluder_margin_m", l.occluder_margin_m)) l.occluder_margin_m = 0.0;
}

LinearSvm train_linear_svm(const std::vector<std::vector<float>>& features,
                           const std::vector<int>& labels, const SvmOptions& options) {
  if (features.size() != labels.size() || features.empty())
    throw InvalidParams("train_linear_svm: features and labels must be non-empty and match");
  if (!(options.c > 0.0) || !(options.eps > 0.0))
    throw InvalidParams("train_linear_svm: C and eps must be positive");
  const std::size_t dim = features.front().size();
  bool has_pos = false, has_neg = false;
  std::vector<std::size_t> start;
  std::vector<feature_node> nodes;
  std::vector<double> y;
  const int bias_index = static_cast<int>(dim) + 1;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (features[i].size() != dim)
      throw InvalidParams("train_linear_svm: feature vectors differ in size");
    if (labels[i] != 1 && labels[i] != -1)
      throw InvalidParams("train_linear_svm: labels must be +1 or -1");
    has_pos |= labels[i] == 1;
    has_neg |= labels[i] == -1;
    start.push_back(nodes.size());
    // Sparse rows: flat depth regions give many exactly-zero HOG cells. liblinear learns the
    // bias as the weight of a constant feature appended to every row.
    for (std::size_t j = 0; j < dim; ++j)
      if (features[i][j] != 0.0f) nodes.push_back({static_cast<int>(j + 1), features[i][j]});
    nodes.push_back({bias_index, 1.0});
    nodes.push_back({-1, 0.0});
    y.push_back(labels[i]);
  }
  if (!has_pos || !has_neg)
    throw InvalidParams("train_linear_svm: training needs both positives and negatives");
  std::vector<feature_node*> rows;
  for (std::size_t s : start) rows.push_back(&nodes[s]);

  problem prob{static_cast<int>(rows.size()), bias_index, y.data(), rows.data(), 1.0};
  parameter param{};
  param.solver_type = L2R_L1LOSS_SVC_DUAL;  // hinge loss: libsvm's C-SVC objective
  param.eps = options.eps;
  param.C = options.c;
  if (const char* err = check_parameter(&prob, &param))
    throw InvalidParams(std::string("train_linear_svm: liblinear rejects the options: ") + err);
  set_print_string_function([](const char*) {});
  // liblinear visits the samples in an order drawn from rand(): seeding it makes the same
  // samples give the same model (a process-wide setting, like the print hook).
  std::srand(1);
  struct Deleter {
    void operator()(model* m) const { free_and_destroy_model(&m); }
  };
  const std::unique_ptr<model, Deleter> m(train(&prob, &param));
  if (!m) throw InvalidParams("train_linear_svm: liblinear returned no model");
  int model_labels[2] = {0, 0};
  get_labels(m.get(), model_labels);
  const int pos = model_labels[0] == 1 ? 0 : 1;  // the decision function of label +1
  LinearSvm out;
  out.weights.resize(dim);
  for (std::size_t j = 0; j < dim; ++j)
    out.weights[j] = get_decfun_coef(m.get(), static_cast<int>(j + 1), pos);
  out.bias = get_decfun_bias(m.get(), pos);
  // The support vectors are the samples on or inside the margin (y (w.x + b) <= 1).
  for (std::size_t i = 0; i < features.size(); ++i) {
    double f = out.bias;
    for (std::size_t j = 0; j < dim; ++j) f += out.weights[j] * features[i][j];
    if (labels[i] * f <= 1.0 + 1e-6) ++out.support_vectors;
  }
  return out;
}

}  // namespace detail
}  // namespace orient
