#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "../tracker/position.hpp"
#include "depth_window.hpp"
#include "hog_features.hpp"
#include "orient/detector.hpp"
#include "orient/error.hpp"
#include "proposals.hpp"

namespace orient {
namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("HogDepthDetectorParams.") + field + " " + why);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// The person's silhouette band of a window: the shoulders and upper arms (forearms below are
// left out of the upper-body box) at depths near the window's reference.
constexpr double kBandTopRel = 0.3;
constexpr double kBandBottomRel = 0.6;
constexpr double kBandNearM = 0.4;  // hands and arms may be in front of the chest
constexpr double kBandFarM = 0.3;
constexpr double kColumnFill = 0.25;  // share of band rows that makes a column the person's
constexpr double kMinWidthRel = 0.3;  // never narrower than this share of the window
constexpr double kMaxGapRel = 0.05;   // a gap this wide (about 3 cm) still joins one body

class HogDepthDetectorImpl final : public HogDepthDetector {
 public:
  HogDepthDetectorImpl(const HogDepthDetectorParams& params, DetectorModel model)
      : params_(params),
        model_(std::move(model)),
        verifier_(params.use_verifier && model_.verifier() ? &*model_.verifier() : nullptr),
        hog_(params.layout) {}

  std::vector<Detection> detect(const DepthFrame& frame, const Camera& camera) const override {
    detail::check_frame(frame, camera);
    const detail::DepthAccess depth = detail::viewed_depth(frame);
    const Scored all = score(depth, camera);
    std::vector<Detection> found;
    for (const Detection& d : all.windows)
      if (d.score >= threshold()) found.push_back(d);
    found = non_max_suppression(std::move(found), params_.nms_iou);
    const Box image{0.0, 0.0, static_cast<double>(depth.width()),
                    static_cast<double>(depth.height())};
    const BoxRegression& regression = model_.box_regression();
    std::vector<Detection> kept;
    for (Detection d : found) {
      // The window's own sample and features, from scoring (same window, same frame).
      const WindowExtras& x = all.extras[all.index_of(d.window)];
      if (verifier_) {
        d.score = verifier_->decision(x.features, d.score);
        if (d.score < params_.verifier_threshold) continue;
      }
      if (params_.refine_width && x.silhouette) {
        const double px = d.window.w / params_.layout.window_width_px;
        const auto [first, last] = *x.silhouette;
        d.box = {d.window.x + first * px, d.window.y, (last - first + 1) * px, d.window.h};
      }
      // A window may reach beyond the border for a person it cuts; the box is what is seen.
      d.box = intersect(d.box, image);
      if (!regression.empty()) d.box = intersect(regression.apply(x.features, d.box), image);
      const double near_limit_m =
          params_.occluder_depth_ratio * camera.pinhole.fy * params_.min_body_height_m / d.window.h;
      if (const auto z =
              detail::torso_surface_depth(depth, camera, d.box, params_.position, near_limit_m))
        d.depth_m = *z;
      kept.push_back(d);
    }
    return kept;
  }

  std::vector<Detection> score_windows(const DepthFrame& frame,
                                       const Camera& camera) const override {
    detail::check_frame(frame, camera);
    return score(detail::viewed_depth(frame), camera).windows;
  }

  const HogDepthDetectorParams& params() const override { return params_; }
  const DetectorModel& model() const override { return model_; }

 private:
  // What detect() needs of a scored window besides its score: its HOG features (for the box
  // regression) and its silhouette's columns (for refine_width), kept so that the winners are
  // not sampled and described a second time.
  struct WindowExtras {
    std::vector<float> features;
    std::optional<std::pair<int, int>> silhouette;
  };

  // Scored windows in scoring order, with their extras at the same index.
  struct Scored {
    std::vector<Detection> windows;
    std::vector<WindowExtras> extras;
    // Equal windows have equal samples and features, so the first one serves.
    std::size_t index_of(const Box& window) const {
      return static_cast<std::size_t>(
          std::find_if(windows.begin(), windows.end(),
                       [&](const Detection& d) { return d.window == window; }) -
          windows.begin());
    }
  };

  Scored score(const detail::DepthAccess& depth, const Camera& camera) const {
    Scorer scorer(*this, depth, camera);
    if (params_.search == SearchMode::depth_guided) {
      // Each blob's first window, then the others of the blobs that passed, in two batches.
      const std::vector<detail::WindowGroup> groups =
          detail::depth_guided_windows(depth, camera, params_);
      std::vector<Box> firsts;
      for (const detail::WindowGroup& g : groups) firsts.push_back(g.first);
      const std::vector<std::optional<double>> first = scorer.score(firsts);
      std::vector<Box> others;
      for (std::size_t k = 0; k < groups.size(); ++k) {
        if (!first[k] || *first[k] < threshold() - cascade_margin()) continue;
        const detail::WindowGroup& g = groups[k];
        if (params_.climb_scales) {  // each step depends on the last score: no batch
          scorer.score(g.shifted);
          if (!scorer.climb(g.smaller, *first[k])) scorer.climb(g.larger, *first[k]);
        } else {
          for (const auto* scales : {&g.shifted, &g.smaller, &g.larger})
            others.insert(others.end(), scales->begin(), scales->end());
        }
      }
      scorer.score(others);
    } else {
      const std::vector<Box> all =
          detail::multiscale_windows(depth.width(), depth.height(), camera, params_);
      constexpr std::size_t kBatch = 64;  // a mosaic of 64 windows is about half a megabyte
      for (std::size_t k = 0; k < all.size(); k += kBatch)
        scorer.score({all.begin() + k, all.begin() + std::min(all.size(), k + kBatch)});
    }
    return std::move(scorer.scored);
  }

  // Scores windows into `scored`, reusing one sample buffer.
  struct Scorer {
    Scorer(const HogDepthDetectorImpl& detector, const detail::DepthAccess& frame_depth,
           const Camera& camera)
        : det(detector), depth(frame_depth), fy(camera.pinhole.fy) {}

    // Appends the windows whose reference depth is in range to `scored`, in order, described in
    // one HOG batch; returns each window's score (nullopt: not scored).
    std::vector<std::optional<double>> score(const std::vector<Box>& windows) {
      const HogDepthDetectorParams& p = det.params_;
      detail::HogBatch batch(det.hog_, windows.size());
      std::vector<std::size_t> kept;
      for (std::size_t k = 0; k < windows.size(); ++k) {
        const Box& w = windows[k];
        if (!detail::sample_depth_window(depth, w, p.layout, sample)) continue;
        const double z = sample.reference_depth_m;
        if (z < p.min_range_m || z > p.max_range_m) continue;
        if (p.search == SearchMode::multiscale && p.multiscale_check_size) {
          const double body_m = w.h * z / fy;
          if (body_m < p.min_body_height_m / 1.25 || body_m > p.max_body_height_m * 1.25) continue;
        }
        batch.add(sample.image);
        WindowExtras x;
        if (p.refine_width) x.silhouette = det.silhouette_columns(sample);
        scored.windows.push_back({w, 0.0, z, w});
        scored.extras.push_back(std::move(x));
        kept.push_back(k);
      }
      batch.compute(features);
      const std::size_t n = static_cast<std::size_t>(p.layout.feature_size());
      const std::size_t base = scored.windows.size() - kept.size();
      std::vector<std::optional<double>> scores(windows.size());
      for (std::size_t i = 0; i < kept.size(); ++i) {
        std::vector<float>& f = scored.extras[base + i].features;
        f.assign(features.begin() + static_cast<std::ptrdiff_t>(i * n),
                 features.begin() + static_cast<std::ptrdiff_t>((i + 1) * n));
        scored.windows[base + i].score = det.model_.score(f);
        scores[kept[i]] = scored.windows[base + i].score;
      }
      return scores;
    }

    // Scores `scales` in order while each beats the best so far; true when the first did.
    bool climb(const std::vector<Box>& scales, double best) {
      for (std::size_t k = 0; k < scales.size(); ++k) {
        const std::optional<double> s = score({scales[k]}).front();
        if (!s || *s <= best) return k > 0;
        best = *s;
      }
      return !scales.empty();
    }

    const HogDepthDetectorImpl& det;
    const detail::DepthAccess& depth;
    double fy;
    detail::WindowSample sample;
    std::vector<float> features;  // a batch's, concatenated
    Scored scored;
  };

  // The window is as wide as a frontal upper body with margin; the box should hug the person:
  // the first and last window columns that are the person's, or nothing when none are. The
  // person is the run of such columns (gaps of up to kMaxGapRel bridged) that covers most of the
  // window's central region: a neighbour at a similar depth beyond a gap of background, or an
  // arm reaching in from the side, is somebody else's.
  std::optional<std::pair<int, int>> silhouette_columns(const detail::WindowSample& sample) const {
    const int nw = params_.layout.window_width_px, nh = params_.layout.window_height_px;
    const int j0 = static_cast<int>(kBandTopRel * nh), j1 = static_cast<int>(kBandBottomRel * nh);
    const int c0 = static_cast<int>(params_.layout.reference_left_rel * nw);
    const int c1 = static_cast<int>(params_.layout.reference_right_rel * nw);
    const int max_gap = static_cast<int>(kMaxGapRel * nw);
    const double z = sample.reference_depth_m;
    int best_first = -1, best_last = -1, best_central = 0;
    int first = -1, last = -1, central = 0;
    const auto close_run = [&] {
      if (first >= 0 && central > best_central) {
        best_first = first;
        best_last = last;
        best_central = central;
      }
      first = -1;
      central = 0;
    };
    for (int i = 0; i < nw; ++i) {
      int n = 0;
      for (int j = j0; j < j1; ++j) {
        const float d = sample.depth_m[static_cast<std::size_t>(j) * nw + i];
        n += d > 0.0f && d >= z - kBandNearM && d <= z + kBandFarM;
      }
      if (n < kColumnFill * (j1 - j0)) continue;
      if (first >= 0 && i - last - 1 > max_gap) close_run();
      if (first < 0) first = i;
      last = i;
      central += i >= c0 && i < c1;
    }
    close_run();
    if (best_first < 0) return std::nullopt;
    // A run narrower than a side-on body is a person the view's border or somebody nearer cuts:
    // the box stays on what is seen, widened about it to the narrowest body.
    const int min_width = static_cast<int>(std::ceil(kMinWidthRel * nw));
    const int missing = min_width - (best_last - best_first + 1);
    if (missing > 0) {
      best_first = std::clamp(best_first - missing / 2, 0, nw - min_width);
      best_last = best_first + min_width - 1;
    }
    return std::make_pair(best_first, best_last);
  }

  // The linear stage's threshold and cascade margin: the verifier's search when it judges.
  double threshold() const {
    return verifier_ ? verifier_->search().candidate_threshold : params_.score_threshold;
  }
  double cascade_margin() const {
    return verifier_ ? verifier_->search().cascade_margin : params_.cascade_margin;
  }

  HogDepthDetectorParams params_;
  DetectorModel model_;
  const DetectorVerifier* verifier_;  ///< model_'s, when in use
  detail::HogComputer hog_;
};

}  // namespace

void HogDepthDetectorParams::validate() const {
  layout.validate();
  position.validate();
  require(positive(min_body_height_m) && positive(max_body_height_m) &&
              min_body_height_m <= max_body_height_m,
          "min_body_height_m/max_body_height_m", "must satisfy 0 < min <= max");
  require(body_height_steps >= 1, "body_height_steps", "must be at least 1");
  require(positive(min_range_m) && positive(max_range_m) && min_range_m < max_range_m &&
              max_range_m <= 100.0,
          "min_range_m/max_range_m", "must satisfy 0 < min < max <= 100 metres");
  require(std::isfinite(score_threshold), "score_threshold", "must be finite");
  require(std::isfinite(verifier_threshold), "verifier_threshold", "must be finite");
  require(std::isfinite(nms_iou) && nms_iou >= 0.0 && nms_iou <= 1.0, "nms_iou",
          "must be in [0, 1]");
  require(max_candidates >= 1, "max_candidates", "must be at least 1");
  require(std::isfinite(cascade_margin) && cascade_margin >= 0.0, "cascade_margin",
          "must be non-negative");
  require(grid_step_px >= 1, "grid_step_px", "must be at least 1");
  require(positive(cell_m) && cell_m <= 1.0, "cell_m", "must be in (0, 1] metres");
  require(std::isfinite(min_point_height_m) && std::isfinite(max_point_height_m) &&
              min_point_height_m < max_point_height_m,
          "min_point_height_m/max_point_height_m", "must satisfy min < max");
  require(std::isfinite(min_top_height_m), "min_top_height_m", "must be finite");
  require(positive(cut_head_top_m) && cut_head_top_m > max_body_height_m, "cut_head_top_m",
          "must be positive and above max_body_height_m");
  require(min_blob_points >= 1, "min_blob_points", "must be at least 1");
  require(positive(max_single_blob_extent_m), "max_single_blob_extent_m", "must be positive");
  require(std::isfinite(peak_prominence_m) && peak_prominence_m >= 0.0, "peak_prominence_m",
          "must be non-negative");
  require(positive(person_half_width_m), "person_half_width_m", "must be positive");
  require(positive(head_radius_m), "head_radius_m", "must be positive");
  require(std::isfinite(scale_step) && scale_step > 1.0 && scale_step <= 4.0, "scale_step",
          "must be in (1, 4]");
  require(multiscale_stride_cells >= 1, "multiscale_stride_cells", "must be at least 1");
  require(std::isfinite(occluder_depth_ratio) && occluder_depth_ratio >= 0.0 &&
              occluder_depth_ratio <= 1.0,
          "occluder_depth_ratio", "must be in [0, 1]");
}

std::vector<Box> propose_windows(const DepthFrame& frame, const Camera& camera,
                                 const HogDepthDetectorParams& params) {
  params.validate();
  detail::check_frame(frame, camera);
  if (params.search == SearchMode::depth_guided)
    return detail::flatten(
        detail::depth_guided_windows(detail::viewed_depth(frame), camera, params));
  return detail::multiscale_windows(frame.width(), frame.height(), camera, params);
}

std::unique_ptr<HogDepthDetector> HogDepthDetector::create(const HogDepthDetectorParams& params,
                                                           DetectorModel model) {
  params.validate();
  if (params.layout != model.layout())
    throw InvalidParams(
        "HogDepthDetectorParams.layout differs from the model's layout (window, cells, blocks, "
        "bins or depth normalisation): the model was trained for another feature layout");
  return std::make_unique<HogDepthDetectorImpl>(params, std::move(model));
}

}  // namespace orient
