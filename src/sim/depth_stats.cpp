#include "orient/sim/depth_stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(fmt::format("DepthStatsParams.{} {}", field, why));
}

inline bool reading(float z) { return z > 0.f && std::isfinite(z); }

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

struct BandSamples {
  std::vector<double> widths, baselines;
};

BandStats summarise(const BandSamples& s) {
  BandStats b;
  b.edges = s.widths.size();
  if (b.edges == 0) {
    b.with_band_fraction = b.mean_width_px = b.median_width_px = b.median_baseline_m = kNaN;
    return b;
  }
  double sum = 0;
  std::size_t banded = 0;
  for (const double w : s.widths) {
    sum += w;
    banded += w > 0 ? 1 : 0;
  }
  b.with_band_fraction = static_cast<double>(banded) / static_cast<double>(b.edges);
  b.mean_width_px = sum / static_cast<double>(b.edges);
  b.median_width_px = median(s.widths);
  b.median_baseline_m = median(s.baselines);
  return b;
}

void add_band(BandSamples& s, int width, double near, double far, double fx) {
  s.widths.push_back(width);
  if (width > 0) s.baselines.push_back(width / (fx * (1.0 / near - 1.0 / far)));
}

/// Scans each row for reading -> [no reading x n] -> reading transitions across a depth edge.
void measure_bands(const cv::Mat& z, const cv::Mat& mask, const DepthStatsParams& p,
                   DepthStats& out) {
  BandSamples left, right, person_left, person_right;
  const auto rel = static_cast<float>(p.edge_jump_rel);
  for (int v = 0; v < z.rows; ++v) {
    const float* r = z.ptr<float>(v);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(v);
    int last = -1;  // column of the last reading
    for (int u = 0; u < z.cols; ++u) {
      if (!reading(r[u])) continue;
      if (last >= 0) {
        const int width = u - last - 1;
        const float a = r[last], b = r[u];
        const float near = std::min(a, b), far = std::max(a, b);
        if (width <= p.max_band_px && far > near * (1.f + rel)) {
          const bool near_right = b < a;  // nearer on the right: the band is on its left
          add_band(near_right ? left : right, width, near, far, p.fx_px);
          if (m && m[near_right ? u : last]) {
            add_band(near_right ? person_left : person_right, width, near, far, p.fx_px);
          }
        }
      }
      last = u;
    }
  }
  out.band_left = summarise(left);
  out.band_right = summarise(right);
  out.person_band_left = summarise(person_left);
  out.person_band_right = summarise(person_right);
}

double hole_fraction(const cv::Mat& z, const cv::Mat& region) {
  std::size_t n = 0, holes = 0;
  for (int v = 0; v < z.rows; ++v) {
    const float* r = z.ptr<float>(v);
    const std::uint8_t* m = region.ptr<std::uint8_t>(v);
    for (int u = 0; u < z.cols; ++u) {
      if (!m[u]) continue;
      ++n;
      holes += reading(r[u]) ? 0 : 1;
    }
  }
  return n ? static_cast<double>(holes) / static_cast<double>(n) : kNaN;
}

void measure_mask(const cv::Mat& z, const cv::Mat& mask, const DepthStatsParams& p,
                  DepthStats& out) {
  out.mask_hole_fraction = out.inner_ring_hole_fraction = out.outer_ring_hole_fraction = kNaN;
  if (mask.empty()) return;
  cv::Mat on = mask != 0;
  if (cv::countNonZero(on) == 0) return;
  out.has_mask = true;
  const cv::Mat k =
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * p.ring_px + 1, 2 * p.ring_px + 1));
  cv::Mat inner, outer;
  // Outside the image counts as outside the mask, so a mask touching the border has a ring there.
  cv::erode(on, inner, k, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::dilate(on, outer, k);
  out.mask_hole_fraction = hole_fraction(z, on);
  out.inner_ring_hole_fraction = hole_fraction(z, on & ~inner);
  out.outer_ring_hole_fraction = hole_fraction(z, outer & ~on);
}

/// Local plane fits on a grid of non-overlapping patches; the patch grid's symmetric coordinates
/// make the least-squares fit closed-form.
void measure_noise(const cv::Mat& z, const DepthStatsParams& p,
                   std::vector<std::vector<double>>& per_bin) {
  const int n = p.noise_patch_px, half = n / 2;
  double suu = 0;  // sum of x^2 over the patch, the same for y
  for (int i = -half; i <= half; ++i) suu += static_cast<double>(i) * i * n;
  const auto rel = static_cast<float>(p.edge_jump_rel);
  const double count = static_cast<double>(n) * n;
  for (int v0 = 0; v0 + n <= z.rows; v0 += n) {
    for (int u0 = 0; u0 + n <= z.cols; u0 += n) {
      double s = 0, sx = 0, sy = 0, s2 = 0;
      bool ok = true;
      for (int i = 0; i < n && ok; ++i) {
        const float* r = z.ptr<float>(v0 + i);
        for (int j = 0; j < n; ++j) {
          const float zz = r[u0 + j];
          if (!reading(zz) || (j > 0 && std::abs(zz - r[u0 + j - 1]) > rel * zz) ||
              (i > 0 && std::abs(zz - z.ptr<float>(v0 + i - 1)[u0 + j]) > rel * zz)) {
            ok = false;
            break;
          }
          s += zz;
          sx += zz * (j - half);
          sy += zz * (i - half);
          s2 += static_cast<double>(zz) * zz;
        }
      }
      if (!ok) continue;
      const double mean = s / count;
      // Residual sum of squares of z - (mean + a x + b y) with a = sx / suu, b = sy / suu.
      const double rss = std::max(0.0, s2 - count * mean * mean - (sx * sx + sy * sy) / suu);
      const auto bin = static_cast<std::size_t>(mean / p.bin_m);
      if (bin < per_bin.size()) per_bin[bin].push_back(std::sqrt(rss / (count - 3.0)));
    }
  }
}

void measure_levels(const cv::Mat& z, const DepthStatsParams& p, DepthStats& out) {
  const auto max_mm = static_cast<long>(std::lround(p.max_depth_m * 1000.0));
  std::vector<std::size_t> counts(static_cast<std::size_t>(max_mm) + 1, 0);
  for (int v = 0; v < z.rows; ++v) {
    const float* r = z.ptr<float>(v);
    for (int u = 0; u < z.cols; ++u) {
      if (!reading(r[u])) continue;
      const long mm = std::lround(static_cast<double>(r[u]) * 1000.0);
      if (mm < max_mm) ++counts[static_cast<std::size_t>(mm)];
    }
  }
  for (DepthBin& b : out.bins) {
    const auto lo = static_cast<long>(std::ceil(b.z_lo_m * 1000.0 - 1e-9));
    const auto hi = std::min(max_mm, static_cast<long>(std::ceil(b.z_hi_m * 1000.0 - 1e-9)));
    std::vector<double> used;
    for (long mm = lo; mm < hi; ++mm) {
      if (counts[static_cast<std::size_t>(mm)] >= static_cast<std::size_t>(p.level_min_count)) {
        used.push_back(static_cast<double>(mm) / 1000.0);
      }
    }
    b.levels = used.size();
    b.level_step_m = kNaN;
    if (used.size() < 2) continue;
    std::vector<double> gaps(used.size() - 1);
    for (std::size_t i = 0; i + 1 < used.size(); ++i) gaps[i] = used[i + 1] - used[i];
    const double limit = 3.0 * median(gaps) + 1e-9;
    double sum = 0;
    std::size_t n = 0;
    for (const double g : gaps) {
      if (g <= limit) {
        sum += g;
        ++n;
      }
    }
    b.level_step_m = sum / static_cast<double>(n);
  }
}

}  // namespace

void DepthStatsParams::validate() const {
  require(std::isfinite(bin_m) && bin_m >= 0.001, "bin_m", "must be >= 0.001 metres");
  require(std::isfinite(max_depth_m) && max_depth_m >= bin_m && max_depth_m <= 100.0, "max_depth_m",
          "must be in [bin_m, 100] metres");
  require(std::isfinite(fx_px) && fx_px > 0.0, "fx_px", "must be > 0 pixels");
  require(std::isfinite(edge_jump_rel) && edge_jump_rel > 0.0, "edge_jump_rel", "must be > 0");
  require(max_band_px >= 1, "max_band_px", "must be >= 1");
  require(ring_px >= 1, "ring_px", "must be >= 1");
  require(noise_patch_px >= 3 && noise_patch_px % 2 == 1, "noise_patch_px", "must be odd and >= 3");
  require(level_min_count >= 1, "level_min_count", "must be >= 1");
}

DepthStats measure_depth(const cv::Mat& depth_m, const cv::Mat& person_mask,
                         const DepthStatsParams& params) {
  params.validate();
  if (depth_m.empty() || depth_m.type() != CV_32FC1) {
    throw BadInput("depth_m", "must be a non-empty CV_32FC1 image");
  }
  if (!person_mask.empty() &&
      (person_mask.type() != CV_8UC1 || person_mask.size() != depth_m.size())) {
    throw BadInput("person_mask", "must be CV_8UC1 of the depth image's size");
  }
  DepthStats out;
  out.width = depth_m.cols;
  out.height = depth_m.rows;
  const auto nbins = static_cast<std::size_t>(std::ceil(params.max_depth_m / params.bin_m - 1e-9));
  out.bins.resize(nbins);
  for (std::size_t i = 0; i < nbins; ++i) {
    out.bins[i].z_lo_m = static_cast<double>(i) * params.bin_m;
    out.bins[i].z_hi_m = std::min(params.max_depth_m, static_cast<double>(i + 1) * params.bin_m);
  }
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* r = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      if (!reading(r[u])) continue;
      ++out.valid;
      const auto bin = static_cast<std::size_t>(r[u] / params.bin_m);
      if (bin < nbins) ++out.bins[bin].pixels;
    }
  }
  out.valid_fraction =
      static_cast<double>(out.valid) / (static_cast<double>(out.width) * out.height);

  measure_mask(depth_m, person_mask, params, out);
  measure_bands(depth_m, person_mask, params, out);
  std::vector<std::vector<double>> noise(nbins);
  measure_noise(depth_m, params, noise);
  for (std::size_t i = 0; i < nbins; ++i) {
    out.bins[i].noise_patches = noise[i].size();
    out.bins[i].noise_m = median(noise[i]);
  }
  measure_levels(depth_m, params, out);
  return out;
}

}  // namespace orient::sim
