#include "orient/contours.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../tracker/position.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("ContourExtractorParams.") + field + " " + why);
}

// One line's person pixels as a dense run: forward distance per column from the first to the
// last person pixel, the columns between them interpolated.
struct LineRun {
  std::vector<double> forward_m;
  double width_m = 0.0;
};

// Eq. 4: `v` (at least 2 values) resampled to n evenly spaced samples, first and last kept.
std::vector<double> resample_linear(const std::vector<double>& v, int n) {
  std::vector<double> out(static_cast<std::size_t>(n));
  const double step = static_cast<double>(v.size() - 1) / (n - 1);
  for (int k = 0; k < n; ++k) {
    const double x = k * step;
    const std::size_t x1 = std::min(static_cast<std::size_t>(x), v.size() - 2);
    out[static_cast<std::size_t>(k)] = (x - x1) * (v[x1 + 1] - v[x1]) + v[x1];
  }
  return out;
}

class ContourExtractorImpl final : public ContourExtractor {
 public:
  explicit ContourExtractorImpl(const ContourExtractorParams& params) : params_(params) {}

  std::optional<std::vector<float>> extract(const DepthFrame& frame, const Camera& camera,
                                            const Box& box) const override {
    frame.validate("depth frame");
    camera.validate();
    const PinholeCamera& cam = camera.pinhole;
    if (frame.width() != cam.width || frame.height() != cam.height)
      throw BadInput("depth frame", "size " + std::to_string(frame.width()) + "x" +
                                        std::to_string(frame.height()) + " is not the camera's " +
                                        std::to_string(cam.width) + "x" +
                                        std::to_string(cam.height));
    if (box.empty()) return std::nullopt;
    const detail::DepthAccess depth(frame);
    const std::optional<double> z_front =
        detail::torso_surface_depth(depth, camera, box, params_.position);
    if (!z_front) return std::nullopt;

    // Forward distance (G's y) of the point at depth z on pixel (u, v)'s ray.
    const Eigen::Matrix3d rot = camera.ground.ground_from_camera().linear();
    const auto forward = [&](double u, double v, double z) {
      return z *
             (rot(1, 0) * (u - cam.cx) / cam.fx + rot(1, 1) * (v - cam.cy) / cam.fy + rot(1, 2));
    };
    // The torso surface sits on the torso centre pixel's ray (torso_surface_depth_m).
    const double front =
        forward(box.cx() - 0.5, box.y + params_.position.torso_centre_rel * box.h - 0.5, *z_front);
    const double lo = front - params_.band_front_m, hi = front + params_.band_behind_m;

    const cv::Rect cols = box.to_rect(cam.width, cam.height);
    std::vector<LineRun> runs;
    double nearest = std::numeric_limits<double>::infinity();
    for (double rel : params_.line_heights_rel) {
      const int row = static_cast<int>(std::floor(box.y + rel * box.h));
      if (row < 0 || row >= cam.height || cols.width <= 0) return std::nullopt;
      std::vector<std::pair<int, double>> person;  // (column, forward distance)
      std::vector<float> z_person;
      for (int x = cols.x; x < cols.x + cols.width; ++x) {
        const float z = depth.at_unchecked(x, row);
        if (!(z > 0.0f)) continue;
        const double f = forward(x, row, z);
        if (f < lo || f > hi) continue;
        person.emplace_back(x, f);
        z_person.push_back(z);
      }
      if (static_cast<int>(person.size()) < params_.min_line_pixels) return std::nullopt;
      LineRun run;
      const int first = person.front().first, last = person.back().first;
      run.forward_m.reserve(static_cast<std::size_t>(last - first + 1));
      for (std::size_t i = 0; i + 1 < person.size(); ++i) {  // Eq. 4 across gaps
        const auto [x1, y1] = person[i];
        const auto [x2, y2] = person[i + 1];
        for (int x = x1; x < x2; ++x)
          run.forward_m.push_back(static_cast<double>(x - x1) * (y2 - y1) / (x2 - x1) + y1);
      }
      run.forward_m.push_back(person.back().second);
      const auto mid = z_person.begin() + static_cast<std::ptrdiff_t>(z_person.size() / 2);
      std::nth_element(z_person.begin(), mid, z_person.end());
      run.width_m = (last - first + 1) * static_cast<double>(*mid) / cam.fx;
      nearest = std::min(nearest, *std::min_element(run.forward_m.begin(), run.forward_m.end()));
      runs.push_back(std::move(run));
    }

    // Section 2.5: minus the body's nearest point, squared, resampled to a fixed width (Eq. 4).
    std::vector<float> features;
    features.reserve(static_cast<std::size_t>(feature_size()));
    for (LineRun& run : runs) {
      for (double& v : run.forward_m) v = std::pow((v - nearest) / params_.value_unit_m, 2);
      for (double v : resample_linear(run.forward_m, params_.samples_per_line))
        features.push_back(static_cast<float>(v));
    }
    if (params_.append_widths_m)
      for (const LineRun& run : runs) features.push_back(static_cast<float>(run.width_m));
    return features;
  }

  int feature_size() const override { return params_.feature_size(); }
  const ContourExtractorParams& params() const override { return params_; }

 private:
  ContourExtractorParams params_;
};

}  // namespace

void ContourExtractorParams::validate() const {
  require(!line_heights_rel.empty(), "line_heights_rel", "must hold at least one line");
  for (double h : line_heights_rel)
    require(std::isfinite(h) && h >= 0.0 && h < 1.0, "line_heights_rel",
            "values must be in [0, 1), got " + std::to_string(h));
  require(samples_per_line >= 2, "samples_per_line",
          "must be at least 2, got " + std::to_string(samples_per_line));
  require(min_line_pixels >= 2, "min_line_pixels",
          "must be at least 2, got " + std::to_string(min_line_pixels));
  require(std::isfinite(band_front_m) && band_front_m >= 0.0, "band_front_m",
          "must be >= 0 metres");
  require(std::isfinite(band_behind_m) && band_behind_m > 0.0, "band_behind_m",
          "must be positive metres");
  require(std::isfinite(value_unit_m) && value_unit_m > 0.0, "value_unit_m",
          "must be positive metres");
  position.validate();
}

int ContourExtractorParams::feature_size() const {
  const int lines = static_cast<int>(line_heights_rel.size());
  return lines * samples_per_line + (append_widths_m ? lines : 0);
}

std::unique_ptr<ContourExtractor> ContourExtractor::create(const ContourExtractorParams& params) {
  params.validate();
  return std::make_unique<ContourExtractorImpl>(params);
}

}  // namespace orient
