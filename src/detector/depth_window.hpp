#pragma once
// Internal: reading depth in metres from a validated frame, and the window sampler the detector
// and the trainer share (normalise_depth_window is its public face).

#include <cmath>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <utility>
#include <vector>

#include "orient/box.hpp"
#include "orient/depth_frame.hpp"
#include "orient/detector.hpp"

namespace orient::detail {

/// Metres at a pixel of a validated CV_16UC1 or CV_32FC1 frame; 0 (no reading) outside it.
/// A range view reads a rectangle of the frame as range instead (see the second constructor).
/// Its `view` is the part the sensor sees (sensor_region): window samples outside it count as
/// outside the image, so a band without depth at the image's edge is not hole-filled with the
/// body beside it.
class DepthAccess {
 public:
  explicit DepthAccess(const DepthFrame& frame)
      : mat_(frame.depth),
        scale_(static_cast<float>(frame.depth_scale)),
        is_u16_(frame.depth.type() == CV_16UC1),
        view_(0, 0, mat_.cols, mat_.rows) {}
  DepthAccess(const DepthFrame& frame, const cv::Rect& view) : DepthAccess(frame) {
    view_ &= view;
  }
  /// The pixels of `roi` (inside the frame; its corner becomes (0, 0)) as range, the distance
  /// from the optical centre: depth x sqrt(1 + row2[y] + col2[x]), with the squared ray slopes
  /// row2 (roi.height) and col2 (roi.width). Computed per pixel read, so that a window sampler
  /// pays for the pixels it samples instead of the whole rectangle. `view` is in the frame's
  /// coordinates.
  DepthAccess(const DepthFrame& frame, const cv::Rect& roi, const cv::Rect& view,
              std::vector<float> row2, std::vector<float> col2)
      : mat_(frame.depth(roi)),
        scale_(static_cast<float>(frame.depth_scale)),
        is_u16_(frame.depth.type() == CV_16UC1),
        view_((view & roi) - roi.tl()),
        row2_(std::move(row2)),
        col2_(std::move(col2)) {}
  int width() const { return mat_.cols; }
  int height() const { return mat_.rows; }
  const cv::Rect& view() const { return view_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < mat_.cols && y < mat_.rows; }
  /// No bounds check: (x, y) must be inside.
  float at_unchecked(int x, int y) const {
    return to_range(is_u16_ ? static_cast<float>(mat_.ptr<std::uint16_t>(y)[x]) * scale_
                            : mat_.ptr<float>(y)[x],
                    x, y);
  }
  float at(int x, int y) const { return inside(x, y) ? at_unchecked(x, y) : 0.0f; }
  /// out[i] = at_unchecked(cols[i], y) for i < n; row y and every cols[i] must be inside. The
  /// row's type and address, and whether this is a range view, are looked up once (the window
  /// sampler's inner loop).
  void sample_row(int y, const int* cols, int n, float* out) const {
    const auto copy = [&](const auto* row, float scale) {
      if (col2_.empty()) {
        for (int i = 0; i < n; ++i) out[i] = row[cols[i]] * scale;
      } else {
        for (int i = 0; i < n; ++i) out[i] = to_range(row[cols[i]] * scale, cols[i], y);
      }
    };
    if (is_u16_)
      copy(mat_.ptr<std::uint16_t>(y), scale_);
    else
      copy(mat_.ptr<float>(y), 1.0f);
  }

 private:
  float to_range(float d, int x, int y) const {
    return col2_.empty() ? d : d * std::sqrt(1.0f + row2_[y] + col2_[x]);
  }

  cv::Mat mat_;
  float scale_;
  bool is_u16_;
  cv::Rect view_;
  std::vector<float> row2_, col2_;  ///< empty unless a range view
};

/// The frame's depth with the view the sensor sees (sensor_region), as windows are sampled.
inline DepthAccess viewed_depth(const DepthFrame& frame) {
  return DepthAccess(frame, sensor_region(frame.depth));
}

/// Marks a window sample that falls outside the image or its view (holes inside it are 0).
inline constexpr float kOutsideImage = -1.0f;

/// One sampled and normalised window; reused across windows to avoid allocations.
struct WindowSample {
  std::vector<float> depth_m;  ///< row-major window grid: metres, 0 = hole, kOutsideImage
  cv::Mat image;               ///< CV_8UC1 window image
  double reference_depth_m = 0.0;
  std::vector<float> scratch;  ///< median buffer
  cv::Mat mask;                ///< background mask buffer
};

/// Samples and normalises `window` into `out` (see normalise_depth_window). False when the
/// central region has no valid depth; `out.depth_m` is filled either way.
bool sample_depth_window(const DepthAccess& depth, const Box& window, const HogDepthLayout& layout,
                         WindowSample& out);

/// The 8-bit value of background and of samples outside the image.
std::uint8_t background_level(const HogDepthLayout& layout);

}  // namespace orient::detail
