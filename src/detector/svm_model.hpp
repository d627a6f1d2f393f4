#pragma once
// Internal: libsvm training of the linear C-SVC behind a DetectorModel. libsvm stays in src/.

#include <vector>

namespace orient::detail {

/// The libsvm options the trainer exposes (the 000 document's Table 2: C-SVC, linear, C = 1).
struct SvmOptions {
  double c = 1.0;
  double eps = 1e-3;        ///< libsvm's stopping tolerance
  double cache_mb = 200.0;  ///< libsvm's kernel cache
};

/// A trained linear SVM collapsed to w and b: decision = w.x + b, > 0 for label +1.
struct LinearSvm {
  std::vector<double> weights;
  double bias = 0.0;
  int support_vectors = 0;
};

/// Trains a two-class linear C-SVC with libsvm on dense feature vectors (all of one size) with
/// labels +1 / -1, and collapses it: w = sum_i alpha_i y_i x_i, b = -rho. Throws InvalidParams
/// when a class is missing, sizes disagree or libsvm rejects the options. libsvm's console
/// output is silenced (its print hook is a process-wide setting).
LinearSvm train_linear_svm(const std::vector<std::vector<float>>& features,
                           const std::vector<int>& labels, const SvmOptions& options);

}  // namespace orient::detail
