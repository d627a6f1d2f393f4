#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "orient/error.hpp"
#include "orient/evaluation.hpp"

namespace orient {

double visible_fraction(const DepthFrame& frame, const Camera& camera, const Box& box,
                        const Eigen::Vector3d& position_g, const PositionParams& region) {
  constexpr double kFrontM = 0.45, kBackM = 0.25;  // chest, arms and a hand in front; the back
  const double z = camera.ground.to_camera(position_g).z();
  const cv::Rect r = Box{box.x + region.torso_left_rel * box.w,
                         box.y + region.torso_top_rel * box.h,
                         (region.torso_right_rel - region.torso_left_rel) * box.w,
                         (region.torso_bottom_rel - region.torso_top_rel) * box.h}
                         .to_rect(frame.width(), frame.height());
  std::size_t on = 0, all = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const double d = frame.metres_at(x, y);
      ++all;
      on += d > 0.0 && d >= z - kFrontM && d <= z + kBackM;
    }
  return all ? static_cast<double>(on) / static_cast<double>(all) : 0.0;
}

void MatchParams::validate() const {
  if (!(min_iou > 0.0 && min_iou <= 1.0))
    throw InvalidParams("MatchParams::min_iou must be in (0, 1], got " + std::to_string(min_iou));
  if (!(min_ignore_cover > 0.0 && min_ignore_cover <= 1.0))
    throw InvalidParams("MatchParams::min_ignore_cover must be in (0, 1], got " +
                        std::to_string(min_ignore_cover));
  if (!(max_floor_distance_m > 0.0 && std::isfinite(max_floor_distance_m)))
    throw InvalidParams("MatchParams::max_floor_distance_m must be positive, got " +
                        std::to_string(max_floor_distance_m));
}

namespace {

constexpr double kMislocalisedIou = 0.1;

double floor_distance_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::hypot(a.x() - b.x(), a.y() - b.y());
}

// At least min_cover of the box's area inside an ignored truth's box (MatchParams).
bool on_ignored(const std::vector<EvalTruth>& truths, const Box& box, double min_cover) {
  return std::any_of(truths.begin(), truths.end(), [&](const EvalTruth& u) {
    return u.ignore && u.box && inside_share(box, *u.box) >= min_cover;
  });
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> match_greedy(
    const std::vector<EvalTruth>& truths, const std::vector<EvalEstimate>& estimates,
    const MatchParams& params) {
  params.validate();
  // (rank key, truth, estimate): box pairs rank by IoU in [min_iou, 1], floor pairs after them
  // by -distance (always below any IoU key).
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t t = 0; t < truths.size(); ++t) {
    for (std::size_t e = 0; e < estimates.size(); ++e) {
      if (truths[t].box) {
        const double v = iou(*truths[t].box, estimates[e].box);
        if (v >= params.min_iou) pairs.emplace_back(v, t, e);
      } else if (truths[t].position_m && estimates[e].position_m) {
        const double d = floor_distance_m(*truths[t].position_m, *estimates[e].position_m);
        if (d <= params.max_floor_distance_m) pairs.emplace_back(-1.0 - d, t, e);
      }
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<bool> truth_taken(truths.size(), false), estimate_taken(estimates.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [key, t, e] : pairs) {
    if (truth_taken[t] || estimate_taken[e]) continue;
    truth_taken[t] = estimate_taken[e] = true;
    out.emplace_back(t, e);
  }
  return out;
}

double average_precision(std::vector<std::pair<double, bool>> hits, std::size_t positives) {
  if (positives == 0) return 0.0;
  std::stable_sort(hits.begin(), hits.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> recall(hits.size()), precision(hits.size());
  std::size_t tp = 0;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    if (hits[k].second) ++tp;
    recall[k] = static_cast<double>(tp) / static_cast<double>(positives);
    precision[k] = static_cast<double>(tp) / static_cast<double>(k + 1);
  }
  for (std::size_t k = hits.size(); k-- > 1;)
    precision[k - 1] = std::max(precision[k - 1], precision[k]);
  double ap = 0.0, previous_recall = 0.0;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    ap += (recall[k] - previous_recall) * precision[k];
    previous_recall = recall[k];
  }
  return ap;
}

DetectionEvaluator::DetectionEvaluator(const MatchParams& params) : params_(params) {
  params_.validate();
}

std::vector<std::pair<std::size_t, std::size_t>> DetectionEvaluator::add_frame(
    const std::vector<EvalTruth>& truths, const std::vector<EvalEstimate>& estimates) {
  const auto matches = match_greedy(truths, estimates, params_);
  ++m_.frames;
  std::vector<int> truth_of_estimate(estimates.size(), -1);
  std::vector<bool> truth_matched(truths.size(), false);
  for (const auto& [t, e] : matches) {
    truth_of_estimate[e] = static_cast<int>(t);
    truth_matched[t] = true;
  }
  for (std::size_t t = 0; t < truths.size(); ++t) {
    if (truths[t].ignore) {
      ++m_.ignored_truths;
      continue;
    }
    ++m_.truths;
    if (!truth_matched[t]) ++m_.false_negatives;
  }
  for (std::size_t e = 0; e < estimates.size(); ++e) {
    const int t = truth_of_estimate[e];
    if (t >= 0 && truths[static_cast<std::size_t>(t)].ignore) continue;
    if (t < 0 && on_ignored(truths, estimates[e].box, params_.min_ignore_cover)) continue;
    ++m_.estimates;
    hits_.emplace_back(estimates[e].score, t >= 0);
    if (t < 0) {
      ++m_.false_positives;
      m_.mislocalised += std::any_of(truths.begin(), truths.end(), [&](const EvalTruth& u) {
        return u.box && iou(*u.box, estimates[e].box) >= kMislocalisedIou;
      });
      continue;
    }
    ++m_.true_positives;
    const EvalTruth& truth = truths[static_cast<std::size_t>(t)];
    if (truth.box) {
      iou_sum_ += iou(*truth.box, estimates[e].box);
      ++iou_pairs_;
    }
    if (truth.position_m && estimates[e].position_m) {
      const double d = floor_distance_m(*truth.position_m, *estimates[e].position_m);
      ++m_.position_pairs;
      position_error_sum_m_ += d;
      m_.max_position_error_m = std::max(m_.max_position_error_m, d);
    }
    if (estimates[e].track_id != 0) {
      const auto it = last_track_of_truth_.find(truth.id);
      if (it != last_track_of_truth_.end() && it->second != estimates[e].track_id) ++m_.id_switches;
      last_track_of_truth_[truth.id] = estimates[e].track_id;
    }
  }
  return matches;
}

DetectionMetrics DetectionEvaluator::metrics() const {
  DetectionMetrics m = m_;
  m.recall =
      m.truths > 0 ? static_cast<double>(m.true_positives) / static_cast<double>(m.truths) : 0.0;
  m.precision = m.estimates > 0
                    ? static_cast<double>(m.true_positives) / static_cast<double>(m.estimates)
                    : 1.0;
  m.average_precision = average_precision(hits_, m.truths);
  m.false_positives_per_100_frames =
      m.frames > 0 ? 100.0 * static_cast<double>(m.false_positives) / static_cast<double>(m.frames)
                   : 0.0;
  m.mean_iou = iou_pairs_ > 0 ? iou_sum_ / static_cast<double>(iou_pairs_) : 0.0;
  m.mean_position_error_m =
      m.position_pairs > 0 ? position_error_sum_m_ / static_cast<double>(m.position_pairs) : 0.0;
  return m;
}

}  // namespace orient
