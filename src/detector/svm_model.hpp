#pragma once
// Internal: training of the linear C-SVC behind a DetectorModel. libsvm and liblinear stay in src/.

#include <vector>

namespace orient {
struct HogDepthLayout;
}

namespace orient::detail {

class ModelFileWriter;
class ModelFileReader;

/// The header lines of a HogDepthLayout (window, cell, block, stride, bins, depth gain,
/// background margin, reference region), written and read in that order by every model that
/// is built on one; read_layout leaves validation to the caller.
void write_layout(ModelFileWriter& w, const HogDepthLayout& layout);
void read_layout(ModelFileReader& r, HogDepthLayout& layout);

/// The options the trainer exposes (the 000 document's Table 2: C-SVC, linear, C = 1).
struct SvmOptions {
  double c = 1.0;
  double eps = 0.01;  ///< liblinear's stopping tolerance (dual coordinate descent)
};

/// A trained linear SVM collapsed to w and b: decision = w.x + b, > 0 for label +1.
struct LinearSvm {
  std::vector<double> weights;
  double bias = 0.0;
  int support_vectors = 0;
};

/// Trains a two-class linear C-SVC (hinge loss, C) on dense feature vectors (all of one size)
/// with labels +1 / -1 and returns w and b. liblinear's dual coordinate descent solves the same
/// problem as libsvm's SMO with a linear kernel (its bias is a constant feature, so it is
/// regularised too), in seconds instead of the hours SMO needs on the document's 16k samples.
/// support_vectors counts the samples on or inside the margin. Throws InvalidParams when a class
/// is missing, sizes disagree or liblinear rejects the options. liblinear's console output is
/// silenced (its print hook is a process-wide setting).
LinearSvm train_linear_svm(const std::vector<std::vector<float>>& features,
                           const std::vector<int>& labels, const SvmOptions& options);

}  // namespace orient::detail
