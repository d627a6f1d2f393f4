#pragma once
// Internal: the cv::HOGDescriptor of a layout, built once per detector.

#include <opencv2/objdetect.hpp>
#include <vector>

#include "orient/detector.hpp"

namespace orient::detail {

class HogComputer {
 public:
  explicit HogComputer(const HogDepthLayout& layout);
  /// Features of a CV_8UC1 window image of the layout's size into `out` (resized).
  void compute(const cv::Mat& window_8u, std::vector<float>& out) const;

 private:
  cv::HOGDescriptor hog_;
};

}  // namespace orient::detail
