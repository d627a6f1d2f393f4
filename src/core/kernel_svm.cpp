#include "kernel_svm.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>

namespace orient::detail {

void put_f32(std::string& out, float v) {
  std::uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((u >> (8 * i)) & 0xffu));
}

void BinaryReader::expect_size(std::size_t expected, const std::string& what) const {
  if (bytes_.size() != expected)
    rd_.fail(std::string("section ") + section_ + " holds " + std::to_string(bytes_.size()) +
             " bytes, " + what + " need " + std::to_string(expected));
}

float BinaryReader::f32() {
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i)
    u |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes_[pos_++])) << (8 * i);
  float v = 0.0f;
  std::memcpy(&v, &u, sizeof v);
  if (!std::isfinite(v)) rd_.fail(std::string("section ") + section_ + " holds a non-finite value");
  return v;
}

Eigen::VectorXf Projection::apply(const std::vector<float>& x) const {
  const Eigen::Map<const Eigen::VectorXf> v(x.data(), static_cast<Eigen::Index>(x.size()));
  return basis * (v - mean).cwiseQuotient(scale);
}

std::string Projection::bytes() const {
  std::string out;
  for (Eigen::Index j = 0; j < mean.size(); ++j) put_f32(out, mean[j]);
  for (Eigen::Index j = 0; j < scale.size(); ++j) put_f32(out, scale[j]);
  for (Eigen::Index i = 0; i < basis.size(); ++i) put_f32(out, basis.data()[i]);
  return out;
}

Projection Projection::parse(std::string_view bytes, std::size_t features, std::size_t components,
                             const ModelFileReader& rd, const char* section) {
  BinaryReader in(bytes, section, rd);
  in.expect_size(4 * features * (components + 2), std::to_string(features) + " features and " +
                                                      std::to_string(components) + " components");
  const auto n = static_cast<Eigen::Index>(features);
  Projection p;
  p.mean.resize(n);
  p.scale.resize(n);
  p.basis.resize(static_cast<Eigen::Index>(components), n);
  for (Eigen::Index j = 0; j < n; ++j) p.mean[j] = in.f32();
  for (Eigen::Index j = 0; j < n; ++j) p.scale[j] = in.f32();
  for (Eigen::Index i = 0; i < p.basis.size(); ++i) p.basis.data()[i] = in.f32();
  if (!(p.scale.array() > 0.0f).all())
    rd.fail(std::string("section ") + section + " holds a scale that is not > 0");
  return p;
}

Projection fit_projection(const std::vector<std::vector<float>>& x, int components,
                          bool standardise) {
  const auto n = static_cast<Eigen::Index>(x.front().size());
  const auto m = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd data(m, n);
  for (std::size_t i = 0; i < x.size(); ++i)
    data.row(static_cast<Eigen::Index>(i)) =
        Eigen::Map<const Eigen::VectorXf>(x[i].data(), n).cast<double>().transpose();
  Projection p;
  const Eigen::RowVectorXd mean = data.colwise().mean();
  data.rowwise() -= mean;
  p.mean = mean.transpose().cast<float>();
  p.scale = Eigen::VectorXf::Ones(n);
  if (standardise) {
    const Eigen::RowVectorXd sd = (data.colwise().squaredNorm() / data.rows()).cwiseSqrt();
    // A constant feature keeps scale 1 (it is 0 after centring).
    p.scale = sd.transpose().unaryExpr([](double v) { return v > 1e-6 ? v : 1.0; }).cast<float>();
    data.array().rowwise() /= p.scale.transpose().cast<double>().array();
  }
  // Eigenvalues ascend: the last columns are the leading components.
  if (m >= n) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(data.transpose() * data);
    p.basis =
        eig.eigenvectors().rightCols(components).rowwise().reverse().transpose().cast<float>();
    return p;
  }
  // Fewer samples than features: the components from the samples' Gram matrix (X X' u = l u
  // gives X' u / |X' u| with the same eigenvalue), an m x m problem instead of n x n.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(data * data.transpose());
  Eigen::MatrixXd basis =
      (data.transpose() * eig.eigenvectors().rightCols(components).rowwise().reverse()).transpose();
  for (Eigen::Index k = 0; k < basis.rows(); ++k) {
    const double norm = basis.row(k).norm();
    if (norm > 0.0) basis.row(k) /= norm;
  }
  p.basis = basis.cast<float>();
  return p;
}

svm_parameter rbf_parameters(int svm_type, double gamma, double c) {
  svm_parameter param{};
  param.svm_type = svm_type;
  param.kernel_type = RBF;
  param.gamma = gamma;
  param.C = c;
  param.eps = 1e-3;
  param.cache_size = 500;
  param.shrinking = 1;
  return param;
}

svm_problem make_problem(const std::vector<std::vector<float>>& x, std::vector<svm_node>& nodes,
                         std::vector<svm_node*>& rows, std::vector<double>& y) {
  nodes.clear();
  rows.clear();
  const std::size_t n = x.front().size();
  std::vector<std::size_t> start;
  for (const auto& v : x) {
    start.push_back(nodes.size());
    for (std::size_t j = 0; j < n; ++j)
      if (v[j] != 0.0f) nodes.push_back({static_cast<int>(j + 1), v[j]});
    nodes.push_back({-1, 0.0});
  }
  for (std::size_t s : start) rows.push_back(&nodes[s]);
  return svm_problem{static_cast<int>(x.size()), y.data(), rows.data()};
}

}  // namespace orient::detail
