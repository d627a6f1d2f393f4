#include "orient/depth_frame.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <string>

#include "orient/error.hpp"

namespace orient {

cv::Mat DepthFrame::metres() const {
  if (depth.type() == CV_32FC1) return depth;
  cv::Mat out;
  depth.convertTo(out, CV_32F, depth_scale);
  return out;
}

void DepthFrame::validate(const std::string& source) const {
  if (depth.empty()) throw BadInput(source, "empty depth frame");
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1)
    throw BadInput(source, "depth must be 16-bit single-channel (or 32-bit float metres), got " +
                               std::to_string(depth.channels()) + " channel(s) of depth type " +
                               std::to_string(depth.depth()));
  if (depth.type() == CV_16UC1 && !(std::isfinite(depth_scale) && depth_scale > 0.0))
    throw BadInput(source, "depth_scale must be positive");
  if (depth.type() == CV_32FC1 && !cv::checkRange(depth, true, nullptr, 0.0, 1e6))
    throw BadInput(source, "float depth holds NaN, Inf or negative values (sanitize_float_depth)");
  if (!colour.empty() && (colour.size() != depth.size() || colour.type() != CV_8UC3))
    throw BadInput(source, "colour frame must be 8-bit BGR of the depth frame's size");
}

cv::Mat sanitize_float_depth(const cv::Mat& depth_m, int* replaced) {
  if (depth_m.type() != CV_32FC1) throw BadInput("depth frame", "sanitize_float_depth needs CV_32FC1");
  cv::Mat out = depth_m.clone();
  int n = 0;
  for (int r = 0; r < out.rows; ++r) {
    float* row = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      if (!std::isfinite(row[c]) || row[c] < 0.0f) {
        row[c] = 0.0f;
        ++n;
      }
    }
  }
  if (replaced) *replaced = n;
  return out;
}

}  // namespace orient
