#include "orient/depth_frame.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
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

namespace {

// Any reading among the pixels (u, v) of [u0, u1) x [v0, v1) on a step x step lattice.
template <typename T>
bool any_reading(const cv::Mat& m, int u0, int u1, int v0, int v1, int step) {
  for (int v = v0; v < v1; v += step) {
    const T* row = m.ptr<T>(v);
    for (int u = u0; u < u1; u += step)
      if (row[u] > T(0)) return true;
  }
  return false;
}

template <typename T>
cv::Rect sensor_region_of(const cv::Mat& m) {
  constexpr int kStep = 4;
  const int w = m.cols, h = m.rows;
  int x0 = 0, x1 = w, y0 = 0, y1 = h;
  // A column (row) is seen when any 4th pixel of it holds a reading; bands are scanned inward.
  while (x0 < w && !any_reading<T>(m, x0, x0 + 1, 0, h, kStep)) ++x0;
  if (x0 == w) return {0, 0, w, h};
  while (!any_reading<T>(m, x1 - 1, x1, 0, h, kStep)) --x1;
  while (!any_reading<T>(m, x0, x1, y0, y0 + 1, kStep)) ++y0;
  while (!any_reading<T>(m, x0, x1, y1 - 1, y1, kStep)) --y1;
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

cv::Rect sensor_region(const cv::Mat& depth) {
  if (depth.type() == CV_16UC1) return sensor_region_of<std::uint16_t>(depth);
  if (depth.type() == CV_32FC1) return sensor_region_of<float>(depth);
  return {0, 0, depth.cols, depth.rows};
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
