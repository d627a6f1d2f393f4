#pragma once
// Internal: what the kernel models share (the orientation regressor's SVRs and the detector's
// verifier): a principal-component projection of raw features, libsvm problems over dense
// samples, and the binary sections their model files store numbers in.

#include <svm.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "model_file.hpp"

namespace orient::detail {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Appends v as little-endian binary32, whatever the host.
void put_f32(std::string& out, float v);

/// Reads a binary section back; a short, oversized or non-finite section is a BadInput of the
/// model file naming the section.
class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, const char* section, const ModelFileReader& rd)
      : bytes_(bytes), section_(section), rd_(rd) {}
  /// Refuses a section whose size is not `expected` before anything is allocated for it.
  void expect_size(std::size_t expected, const std::string& what) const;
  float f32();
  std::uint8_t u8() { return static_cast<std::uint8_t>(bytes_[pos_++]); }

 private:
  std::string_view bytes_;
  const char* section_;
  const ModelFileReader& rd_;
  std::size_t pos_ = 0;
};

/// Raw features -> SVM inputs: standardised (z = (x - mean) / scale; scale 1 when fitted
/// without standardising), then projected onto the leading principal components. The few
/// components keep a model file small and each kernel value cheap; the dropped ones are mostly
/// HOG noise.
struct Projection {
  Eigen::VectorXf mean, scale;  ///< per raw feature
  RowMatrix basis;              ///< components x raw features, orthonormal rows

  Eigen::VectorXf apply(const std::vector<float>& x) const;
  /// The section: binary32 mean and scale per raw feature, then the components' rows.
  std::string bytes() const;
  /// The section `section` of `rd`'s file; BadInput when its size or values are wrong.
  static Projection parse(std::string_view bytes, std::size_t features, std::size_t components,
                          const ModelFileReader& rd, const char* section = "projection");
};

/// The mean, the scale (each feature's standard deviation when `standardise`, else 1) and the
/// `components` leading principal components of the (standardised) samples, all of one size;
/// components must not exceed the feature count.
Projection fit_projection(const std::vector<std::vector<float>>& x, int components,
                          bool standardise = true);

/// libsvm's parameters for an RBF kernel exp(-gamma |u - v|^2) of type svm_type (C_SVC,
/// EPSILON_SVR) with cost c: tolerance 1e-3, a 500 MB kernel cache, shrinking on.
svm_parameter rbf_parameters(int svm_type, double gamma, double c);

/// libsvm's sparse rows over dense samples; `nodes` must outlive the problem.
svm_problem make_problem(const std::vector<std::vector<float>>& x, std::vector<svm_node>& nodes,
                         std::vector<svm_node*>& rows, std::vector<double>& y);

}  // namespace orient::detail
