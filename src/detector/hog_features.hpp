#pragma once
// Internal: the cv::HOGDescriptor of a layout, built once per detector.

#include <cstddef>
#include <opencv2/objdetect.hpp>
#include <vector>

#include "orient/detector.hpp"

namespace orient::detail {

class HogComputer {
 public:
  explicit HogComputer(const HogDepthLayout& layout);
  /// Features of a CV_8UC1 window image of the layout's size into `out` (resized).
  void compute(const cv::Mat& window_8u, std::vector<float>& out) const;
  const cv::Size& window_size() const { return hog_.winSize; }

 private:
  friend class HogBatch;
  // Throws InvalidParams unless the image is CV_8UC1 of the layout's window size.
  void check_window(const cv::Mat& window_8u) const;
  cv::HOGDescriptor hog_;
};

/// Window images laid side by side, each inside a one-pixel reflected border, and described in
/// one cv::HOGDescriptor pass: its set-up (the gradient of the whole image, the block tables) is
/// then paid once, not per window, about a seventh of the work. The features equal
/// HogComputer::compute's of each window alone, since the gradient reads only the pixels next to
/// each one and the blocks only the window's own.
class HogBatch {
 public:
  /// Room for `capacity` windows of `hog`'s size.
  HogBatch(const HogComputer& hog, std::size_t capacity);
  /// Copies in a window image (CV_8UC1 of the layout's size); at most `capacity` of them.
  void add(const cv::Mat& window_8u);
  /// Features of the windows added, in the order added: feature_size() values each.
  void compute(std::vector<float>& out) const;

 private:
  const HogComputer& hog_;
  cv::Mat mosaic_;
  std::vector<cv::Point> locations_;
};

}  // namespace orient::detail
