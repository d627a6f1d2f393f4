#include "hog_features.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "orient/error.hpp"

namespace orient {
namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("HogDepthLayout.") + field + " " + why);
}

bool fraction(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

}  // namespace

int HogDepthLayout::feature_size() const {
  const int across = (window_width_px - block_px) / block_stride_px + 1;
  const int down = (window_height_px - block_px) / block_stride_px + 1;
  const int cells = (block_px / cell_px) * (block_px / cell_px);
  return across * down * cells * bins;
}

void HogDepthLayout::validate() const {
  require(cell_px > 0, "cell_px", "must be positive, got " + std::to_string(cell_px));
  require(block_px >= cell_px && block_px % cell_px == 0, "block_px",
          "must be a multiple of cell_px, got " + std::to_string(block_px));
  require(block_stride_px > 0 && block_stride_px % cell_px == 0, "block_stride_px",
          "must be a positive multiple of cell_px, got " + std::to_string(block_stride_px));
  require(window_width_px >= block_px && (window_width_px - block_px) % block_stride_px == 0,
          "window_width_px",
          "must be block_px + k * block_stride_px, got " + std::to_string(window_width_px));
  require(window_height_px >= block_px && (window_height_px - block_px) % block_stride_px == 0,
          "window_height_px",
          "must be block_px + k * block_stride_px, got " + std::to_string(window_height_px));
  require(bins > 0 && bins <= 180, "bins", "must be in [1, 180], got " + std::to_string(bins));
  require(std::isfinite(depth_gain_per_m) && depth_gain_per_m > 0.0, "depth_gain_per_m",
          "must be positive");
  require(std::isfinite(background_margin_m) && background_margin_m > 0.0, "background_margin_m",
          "must be positive");
  require(std::isfinite(occluder_margin_m) && occluder_margin_m >= 0.0, "occluder_margin_m",
          "must be finite and >= 0");
  require(fraction(reference_left_rel) && fraction(reference_right_rel) &&
              reference_left_rel < reference_right_rel,
          "reference_left_rel/reference_right_rel", "must satisfy 0 <= left < right <= 1");
  require(fraction(reference_top_rel) && fraction(reference_bottom_rel) &&
              reference_top_rel < reference_bottom_rel,
          "reference_top_rel/reference_bottom_rel", "must satisfy 0 <= top < bottom <= 1");
}

bool HogDepthLayout::operator==(const HogDepthLayout& o) const {
  return window_width_px == o.window_width_px && window_height_px == o.window_height_px &&
         cell_px == o.cell_px && block_px == o.block_px && block_stride_px == o.block_stride_px &&
         bins == o.bins && depth_gain_per_m == o.depth_gain_per_m &&
         background_margin_m == o.background_margin_m &&
         reference_left_rel == o.reference_left_rel &&
         reference_right_rel == o.reference_right_rel && reference_top_rel == o.reference_top_rel &&
         reference_bottom_rel == o.reference_bottom_rel && occluder_margin_m == o.occluder_margin_m;
}

namespace detail {

// Unsigned gradients (0-180 degrees, the 000 document's Eq. 2) and no gamma correction: the grey
// levels are a linear depth code, and a square root would compress the near side's relief.
HogComputer::HogComputer(const HogDepthLayout& layout)
    : hog_(cv::Size(layout.window_width_px, layout.window_height_px),
           cv::Size(layout.block_px, layout.block_px),
           cv::Size(layout.block_stride_px, layout.block_stride_px),
           cv::Size(layout.cell_px, layout.cell_px), layout.bins, 1, -1.0, cv::HOGDescriptor::L2Hys,
           0.2, false, cv::HOGDescriptor::DEFAULT_NLEVELS, false) {
  layout.validate();
}

void HogComputer::check_window(const cv::Mat& window_8u) const {
  if (window_8u.type() != CV_8UC1 || window_8u.size() != hog_.winSize)
    throw InvalidParams("hog_features: the window image must be CV_8UC1 of " +
                        std::to_string(hog_.winSize.width) + "x" +
                        std::to_string(hog_.winSize.height) + " pixels");
}

void HogComputer::compute(const cv::Mat& window_8u, std::vector<float>& out) const {
  check_window(window_8u);
  hog_.compute(window_8u, out);
}

HogBatch::HogBatch(const HogComputer& hog, std::size_t capacity)
    : hog_(hog),
      // Zeros: the gradient of the last tile's border reads the column beyond it.
      mosaic_(cv::Mat::zeros(hog.window_size().height + 2,
                             static_cast<int>(capacity) * (hog.window_size().width + 2), CV_8UC1)) {
  locations_.reserve(capacity);
}

void HogBatch::add(const cv::Mat& window_8u) {
  hog_.check_window(window_8u);
  const cv::Size size = hog_.window_size();
  const int x = static_cast<int>(locations_.size()) * (size.width + 2);
  if (x >= mosaic_.cols) throw InvalidParams("HogBatch: more windows than its capacity");
  // The border cv::HOGDescriptor's gradient gives a lone window (reflect-101).
  cv::copyMakeBorder(window_8u, mosaic_(cv::Rect(x, 0, size.width + 2, size.height + 2)), 1, 1, 1,
                     1, cv::BORDER_REFLECT_101);
  locations_.emplace_back(x + 1, 1);
}

void HogBatch::compute(std::vector<float>& out) const {
  out.clear();
  if (locations_.empty()) return;
  const int used = static_cast<int>(locations_.size()) * (hog_.window_size().width + 2);
  hog_.hog_.compute(mosaic_.colRange(0, used), out, cv::Size(), cv::Size(), locations_);
}

}  // namespace detail

std::vector<float> hog_features(const cv::Mat& window_8u, const HogDepthLayout& layout) {
  std::vector<float> out;
  detail::HogComputer(layout).compute(window_8u, out);
  return out;
}

}  // namespace orient
