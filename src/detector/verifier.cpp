// DetectorVerifier: an RBF C-SVC from libsvm over (linear score, principal components of HOG),
// evaluated densely over its support vectors.
#include "verifier.hpp"

#include <svm.h>

#include <cmath>
#include <string>
#include <utility>

#include "orient/error.hpp"

namespace orient {

DetectorVerifier::DetectorVerifier(std::shared_ptr<const detail::VerifierData> data)
    : data_(std::move(data)) {
  if (!data_) throw InvalidParams("DetectorVerifier: no data");
  const detail::VerifierData& d = *data_;
  const auto k = d.projection.basis.rows();
  if (d.sv.cols() != k + 1 || d.coef.size() != d.sv.rows() || d.sv_sq.size() != d.sv.rows() ||
      d.projection.mean.size() != d.projection.basis.cols() ||
      d.projection.scale.size() != d.projection.basis.cols() || !std::isfinite(d.rho) ||
      !(std::isfinite(d.gamma) && d.gamma > 0.0) || !std::isfinite(d.search.candidate_threshold) ||
      !(std::isfinite(d.search.cascade_margin) && d.search.cascade_margin >= 0.0))
    throw InvalidParams("DetectorVerifier: inconsistent sizes or invalid values");
}

double DetectorVerifier::decision(const std::vector<float>& features, double score) const {
  const detail::VerifierData& d = *data_;
  if (static_cast<Eigen::Index>(features.size()) != d.projection.basis.cols())
    throw InvalidParams("DetectorVerifier::decision: " + std::to_string(features.size()) +
                        " features for a verifier of " + std::to_string(d.projection.basis.cols()));
  Eigen::VectorXf v(d.sv.cols());
  v[0] = static_cast<float>(score);
  v.tail(d.sv.cols() - 1) = d.projection.apply(features);
  const Eigen::ArrayXf d2 =
      ((d.sv_sq.array() + v.squaredNorm()) - 2.0f * (d.sv * v).array()).max(0.0f);
  return static_cast<double>(d.coef.dot((d2 * static_cast<float>(-d.gamma)).exp().matrix())) -
         d.rho;
}

const DetectorVerifier::Search& DetectorVerifier::search() const { return data_->search; }
std::size_t DetectorVerifier::components() const {
  return static_cast<std::size_t>(data_->projection.basis.rows());
}
std::size_t DetectorVerifier::support_vectors() const {
  return static_cast<std::size_t>(data_->sv.rows());
}

namespace detail {
namespace {

DetectorVerifier make(VerifierData d) {
  d.sv_sq = d.sv.rowwise().squaredNorm();
  return DetectorVerifier(std::make_shared<const VerifierData>(std::move(d)));
}

}  // namespace

DetectorVerifier fit_verifier(const std::vector<std::vector<float>>& features,
                              const std::vector<double>& scores, const std::vector<int>& labels,
                              const DetectorVerifier::Search& search,
                              const VerifierOptions& options) {
  if (features.empty() || features.size() != scores.size() || features.size() != labels.size())
    throw InvalidParams("fit_verifier: features, scores and labels must be non-empty and match");
  bool pos = false, neg = false;
  for (int l : labels) {
    if (l != 1 && l != -1) throw InvalidParams("fit_verifier: labels must be +1 or -1");
    (l > 0 ? pos : neg) = true;
  }
  if (!pos || !neg) throw InvalidParams("fit_verifier: training needs both labels");
  const int components = std::min(options.components, static_cast<int>(features.front().size()));
  VerifierData d;
  d.search = search;
  // Plain principal components: HOG cells are already normalised per block, and standardising
  // would lift the rare ones (mostly noise) to the common ones' weight.
  d.projection = fit_projection(features, components, false);
  std::vector<std::vector<float>> inputs;
  inputs.reserve(features.size());
  for (std::size_t i = 0; i < features.size(); ++i) {
    const Eigen::VectorXf z = d.projection.apply(features[i]);
    std::vector<float> v{static_cast<float>(scores[i])};
    v.insert(v.end(), z.data(), z.data() + z.size());
    inputs.push_back(std::move(v));
  }
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
  std::vector<double> y(labels.begin(), labels.end());
  const svm_problem problem = make_problem(inputs, nodes, rows, y);
  const SvmModelPtr m =
      svm_train_checked(problem, rbf_parameters(C_SVC, options.gamma, options.c));
  // libsvm's first label is the first class it saw: its decision function favours that one.
  const float sign = m->label[0] == 1 ? 1.0f : -1.0f;
  const auto width = static_cast<Eigen::Index>(components) + 1;
  d.sv = RowMatrix::Zero(m->l, width);
  d.coef.resize(m->l);
  for (int i = 0; i < m->l; ++i) {
    for (const svm_node* p = m->SV[i]; p->index != -1; ++p)
      d.sv(i, p->index - 1) = static_cast<float>(p->value);
    d.coef[i] = sign * static_cast<float>(m->sv_coef[0][i]);
  }
  d.rho = sign * m->rho[0];
  d.gamma = options.gamma;
  return make(std::move(d));
}

void write_verifier_header(ModelFileWriter& w, const DetectorVerifier& v) {
  const VerifierData& d = v.data();
  w.header("verifier", d.search.candidate_threshold, d.search.cascade_margin, v.components(),
           v.support_vectors(), d.gamma, d.rho);
}

void write_verifier_sections(ModelFileWriter& w, const DetectorVerifier& v) {
  const VerifierData& d = v.data();
  std::string svm;
  for (Eigen::Index i = 0; i < d.sv.rows(); ++i) {
    put_f32(svm, d.coef[i]);
    for (Eigen::Index j = 0; j < d.sv.cols(); ++j) put_f32(svm, d.sv(i, j));
  }
  w.section("verifier_projection", d.projection.bytes()).section("verifier_svm", svm);
}

bool read_verifier_header(ModelFileReader& r, VerifierHeader& h) {
  return r.optional_values("verifier", h.search.candidate_threshold, h.search.cascade_margin,
                           h.components, h.support_vectors, h.gamma, h.rho);
}

DetectorVerifier read_verifier_sections(ModelFileReader& r, const VerifierHeader& h,
                                        std::size_t features) {
  if (h.components < 1 || h.components > features || h.support_vectors < 1)
    r.fail("verifier: " + std::to_string(h.components) + " components and " +
           std::to_string(h.support_vectors) + " support vectors for " + std::to_string(features) +
           " features");
  VerifierData d;
  d.search = h.search;
  d.gamma = h.gamma;
  d.rho = h.rho;
  d.projection = Projection::parse(r.section("verifier_projection"), features, h.components, r,
                                   "verifier_projection");
  const std::string_view bytes = r.section("verifier_svm");
  const std::size_t width = h.components + 1;
  if (h.support_vectors > bytes.size() / (4 * (width + 1)))
    r.fail("section verifier_svm is too short for " + std::to_string(h.support_vectors) +
           " support vectors");
  BinaryReader in(bytes, "verifier_svm", r);
  in.expect_size(4 * h.support_vectors * (width + 1), std::to_string(h.support_vectors) +
                                                          " support vectors of " +
                                                          std::to_string(width) + " values");
  d.sv.resize(static_cast<Eigen::Index>(h.support_vectors), static_cast<Eigen::Index>(width));
  d.coef.resize(d.sv.rows());
  for (Eigen::Index i = 0; i < d.sv.rows(); ++i) {
    d.coef[i] = in.f32();
    for (Eigen::Index j = 0; j < d.sv.cols(); ++j) d.sv(i, j) = in.f32();
  }
  try {
    return make(std::move(d));
  } catch (const InvalidParams& e) {
    r.fail(e.what());
  }
}

}  // namespace detail
}  // namespace orient
