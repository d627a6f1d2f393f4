#pragma once
// Internal: reading depth in metres from a validated frame, and the window sampler the detector
// and the trainer share (normalise_depth_window is its public face).

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "orient/box.hpp"
#include "orient/depth_frame.hpp"
#include "orient/detector.hpp"

namespace orient::detail {

/// Metres at a pixel of a validated CV_16UC1 or CV_32FC1 frame; 0 (no reading) outside it.
class DepthAccess {
 public:
  explicit DepthAccess(const DepthFrame& frame)
      : mat_(frame.depth),
        scale_(static_cast<float>(frame.depth_scale)),
        is_u16_(frame.depth.type() == CV_16UC1) {}
  int width() const { return mat_.cols; }
  int height() const { return mat_.rows; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < mat_.cols && y < mat_.rows; }
  /// No bounds check: (x, y) must be inside.
  float at_unchecked(int x, int y) const {
    return is_u16_ ? static_cast<float>(mat_.ptr<std::uint16_t>(y)[x]) * scale_
                   : mat_.ptr<float>(y)[x];
  }
  float at(int x, int y) const { return inside(x, y) ? at_unchecked(x, y) : 0.0f; }

 private:
  cv::Mat mat_;
  float scale_;
  bool is_u16_;
};

/// Marks a window sample that falls outside the image (holes inside it are 0).
inline constexpr float kOutsideImage = -1.0f;

/// One sampled and normalised window; reused across windows to avoid allocations.
struct WindowSample {
  std::vector<float> depth_m;  ///< row-major window grid: metres, 0 = hole, kOutsideImage
  cv::Mat image;               ///< CV_8UC1 window image
  double reference_depth_m = 0.0;
  std::vector<float> scratch;  ///< median buffer
  std::vector<int> fill;       ///< hole-fill buffer
};

/// Samples and normalises `window` into `out` (see normalise_depth_window). False when the
/// central region has no valid depth; `out.depth_m` is filled either way.
bool sample_depth_window(const DepthAccess& depth, const Box& window, const HogDepthLayout& layout,
                         WindowSample& out);

/// The 8-bit value of background and of samples outside the image.
std::uint8_t background_level(const HogDepthLayout& layout);

}  // namespace orient::detail
