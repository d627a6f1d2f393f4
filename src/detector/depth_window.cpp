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
void fill_row_holes(std::uint8_t* row, const float* depth, int n, std::uint8_t background,
                    std::vector<int>& nearest) {
  nearest.assign(static_cast<std::size_t>(n), -1);
  int last = -1;
  for (int i = 0; i < n; ++i) {
    if (depth[i] != 0.0f) last = i;
    nearest[i] = last;
  }
  last = -1;
  for (int i = n - 1; i >= 0; --i) {
    if (depth[i] != 0.0f) {
      last = i;
      continue;
    }
    const int left = nearest[i];
    int pick = left;
    if (last >= 0 && (left < 0 || last - i < i - left)) pick = last;
    nearest[i] = pick;
  }
  for (int i = 0; i < n; ++i)
    if (depth[i] == 0.0f) row[i] = nearest[i] >= 0 ? row[nearest[i]] : background;
}

}  // namespace

std::uint8_t background_level(const HogDepthLayout& layout) {
  return level(128.0 - layout.depth_gain_per_m * layout.background_margin_m);
}

bool sample_depth_window(const DepthAccess& depth, const Box& window, const HogDepthLayout& layout,
                         WindowSample& out) {
  const int nw = layout.window_width_px, nh = layout.window_height_px;
  out.depth_m.resize(static_cast<std::size_t>(nw) * nh);
  // Columns outside the view read kOutsideImage as -1 here.
  const cv::Rect& view = depth.view();
  std::vector<int> cols(static_cast<std::size_t>(nw));
  for (int i = 0; i < nw; ++i) {
    const int x = sample_index(window.x, window.w, i, nw);
    cols[i] = x >= view.x && x < view.x + view.width ? x : -1;
  }
  for (int j = 0; j < nh; ++j) {
    const int y = sample_index(window.y, window.h, j, nh);
    float* row = &out.depth_m[static_cast<std::size_t>(j) * nw];
    if (y < view.y || y >= view.y + view.height)
      std::fill(row, row + nw, kOutsideImage);
    else
      depth.sample_row(y, cols.data(), nw, kOutsideImage, row);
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

  const std::uint8_t background = background_level(layout);
  const double far_m = z_ref + layout.background_margin_m;
  out.image.create(nh, nw, CV_8UC1);
  for (int j = 0; j < nh; ++j) {
    const float* d = &out.depth_m[static_cast<std::size_t>(j) * nw];
    std::uint8_t* v = out.image.ptr<std::uint8_t>(j);
    bool holes = false;
    for (int i = 0; i < nw; ++i) {
      if (d[i] == kOutsideImage || d[i] > far_m)
        v[i] = background;
      else if (d[i] > 0.0f)
        v[i] = level(128.0 + layout.depth_gain_per_m * (z_ref - d[i]));
      else
        holes |= d[i] == 0.0f;
    }
    if (holes) fill_row_holes(v, d, nw, background, out.fill);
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
