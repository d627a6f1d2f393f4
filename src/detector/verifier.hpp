#pragma once
// Internal: the verifier's data, its training and its model file sections (DetectorVerifier is
// its public face).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "../core/kernel_svm.hpp"
#include "orient/detector.hpp"

namespace orient::detail {

/// f(v) = sum_i coef_i exp(-gamma |sv_i - v|^2) - rho with v = (score, projection(HOG)),
/// oriented so that f > 0 means "person".
struct VerifierData {
  DetectorVerifier::Search search;
  Projection projection;
  RowMatrix sv;  ///< support vectors x (1 + components)
  Eigen::VectorXf coef;
  Eigen::VectorXf sv_sq;  ///< |sv_i|^2
  double rho = 0.0;
  double gamma = 0.0;
};

struct VerifierOptions {
  int components = 64;
  double gamma = 0.05;
  double c = 10.0;
};

/// Trains the verifier on candidates (HOG features, linear score, label +1 person / -1 not);
/// both labels must occur. Throws InvalidParams when they do not, or sizes disagree.
DetectorVerifier fit_verifier(const std::vector<std::vector<float>>& features,
                              const std::vector<double>& scores, const std::vector<int>& labels,
                              const DetectorVerifier::Search& search,
                              const VerifierOptions& options);

/// The model file's parts: the header line (before any section) and the two sections.
void write_verifier_header(ModelFileWriter& w, const DetectorVerifier& v);
void write_verifier_sections(ModelFileWriter& w, const DetectorVerifier& v);
/// Reads them back for a layout of `features` HOG features: the header line when present
/// (false: the file has no verifier), then, after the other sections, the sections.
struct VerifierHeader {
  DetectorVerifier::Search search;
  std::size_t components = 0, support_vectors = 0;
  double gamma = 0.0, rho = 0.0;
};
bool read_verifier_header(ModelFileReader& r, VerifierHeader& h);
DetectorVerifier read_verifier_sections(ModelFileReader& r, const VerifierHeader& h,
                                        std::size_t features);

}  // namespace orient::detail
