#include "depth_window.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "orient/error.hpp"

namespace orient::detail {
namespace {

std::uint8_t level(double v) { return cv::saturate_cast<std::uint8_t>(v); }

// The pixel under sample i of n across [origin, origin + extent); clamped so that an absurd box
// reads "outside the image" instead of overflowing the int.
int sample_index(double origin, double extent, int i, int n) {
  return static_cast<int>(std::clamp(std::floor(origin + (i + 0.5) * extent / n), -1.0, 1e9));
}

// Holes take the value of the nearest non-hole sample in their row (the left one on a tie), so a
// dropout inside the body does not draw a background-coloured spot with edges all round it.
void fill_row_holes(std::uint8_t* row, const float* depth, int n, std::uint8_t background) {
  for (int i = 0; i < n;) {
    if (depth[i] != 0.0f) {
      ++i;
      continue;
    }
    int end = i;
    while (end < n && depth[end] == 0.0f) ++end;
    const int left = i - 1;  // the run of holes [i, end) lies between left and end
    for (int k = i; k < end; ++k) {
      const bool right_nearer = end < n && (left < 0 || end - k < k - left);
      row[k] = right_nearer ? row[end] : left >= 0 ? row[left] : background;
    }
    i = end;
  }
}

}  // namespace

std::uint8_t background_level(const HogDepthLayout& layout) {
  return level(128.0 - layout.depth_gain_per_m * layout.background_margin_m);
}

bool sample_depth_window(const DepthAccess& depth, const Box& window, const HogDepthLayout& layout,
                         WindowSample& out) {
  const int nw = layout.window_width_px, nh = layout.window_height_px;
  out.depth_m.resize(static_cast<std::size_t>(nw) * nh);
  // Samples outside the view read kOutsideImage. The columns increase with i, so those inside
  // it are one span [first, last).
  const cv::Rect& view = depth.view();
  std::vector<int> cols(static_cast<std::size_t>(nw));
  int first = nw, last = 0;
  for (int i = 0; i < nw; ++i) {
    cols[i] = sample_index(window.x, window.w, i, nw);
    if (cols[i] >= view.x && cols[i] < view.x + view.width) {
      first = std::min(first, i);
      last = i + 1;
    }
  }
  for (int j = 0; j < nh; ++j) {
    const int y = sample_index(window.y, window.h, j, nh);
    float* row = &out.depth_m[static_cast<std::size_t>(j) * nw];
    if (y < view.y || y >= view.y + view.height || first >= last) {
      std::fill(row, row + nw, kOutsideImage);
      continue;
    }
    std::fill(row, row + first, kOutsideImage);
    depth.sample_row(y, cols.data() + first, last - first, row + first);
    std::fill(row + last, row + nw, kOutsideImage);
  }

  // z_ref: median valid depth of the central region (the chest of an upper-body window).
  const int i0 = static_cast<int>(std::floor(layout.reference_left_rel * nw));
  const int i1 = std::max(i0 + 1, static_cast<int>(std::ceil(layout.reference_right_rel * nw)));
  const int j0 = static_cast<int>(std::floor(layout.reference_top_rel * nh));
  const int j1 = std::max(j0 + 1, static_cast<int>(std::ceil(layout.reference_bottom_rel * nh)));
  out.scratch.clear();
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      const float d = out.depth_m[static_cast<std::size_t>(j) * nw + i];
      if (d > 0.0f) out.scratch.push_back(d);
    }
  // Fewer than 1 in 20 valid samples is no reference worth normalising to.
  const std::size_t region = static_cast<std::size_t>(i1 - i0) * static_cast<std::size_t>(j1 - j0);
  if (out.scratch.empty() || out.scratch.size() * 20 < region) return false;
  const auto mid = out.scratch.begin() + static_cast<std::ptrdiff_t>(out.scratch.size() / 2);
  std::nth_element(out.scratch.begin(), mid, out.scratch.end());
  const double z_ref = *mid;
  out.reference_depth_m = z_ref;

  // The depth code in one vectorised pass, saturated; then the background value where a sample
  // is outside the view (kOutsideImage), beyond far_m or, when the occluder margin is on, nearer
  // than near_m (off: 0, below which only kOutsideImage lies; holes are filled after).
  const double gain = layout.depth_gain_per_m;
  const double far_m = z_ref + layout.background_margin_m;
  const double near_m = layout.occluder_margin_m > 0.0 ? z_ref - layout.occluder_margin_m : 0.0;
  const cv::Mat d(nh, nw, CV_32FC1, out.depth_m.data());
  d.convertTo(out.image, CV_8UC1, -gain, 128.0 + gain * z_ref);
  cv::inRange(d, near_m, far_m, out.mask);
  cv::bitwise_not(out.mask, out.mask);
  const std::uint8_t background = background_level(layout);
  out.image.setTo(background, out.mask);
  for (int j = 0; j < nh; ++j) {
    const float* row = d.ptr<float>(j);
    if (std::find(row, row + nw, 0.0f) != row + nw)
      fill_row_holes(out.image.ptr<std::uint8_t>(j), row, nw, background);
  }
  return true;
}

}  // namespace orient::detail

namespace orient {

std::optional<DepthWindow> normalise_depth_window(const DepthFrame& frame, const Box& window,
                                                  const HogDepthLayout& layout) {
  layout.validate();
  frame.validate("depth frame");
  if (!(window.w > 0.0 && window.h > 0.0 && std::isfinite(window.x) && std::isfinite(window.y) &&
        std::isfinite(window.w) && std::isfinite(window.h)))
    return std::nullopt;
  detail::WindowSample sample;
  if (!detail::sample_depth_window(detail::viewed_depth(frame), window, layout, sample))
    return std::nullopt;
  return DepthWindow{sample.image, sample.reference_depth_m};
}

}  // namespace orient
