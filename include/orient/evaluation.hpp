#pragma once
// Scoring estimates against ground truth (docs/formats.md, "Metrics"): one-to-one greedy matching
// by box IoU (or floor distance without boxes), recall, precision, average precision, floor
// position error and identity switches over a sequence. Shared by orient-cli's evaluations.

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "orient/box.hpp"

namespace orient {

/// One ground-truth person of one frame.
struct EvalTruth {
  int id = 0;                                 ///< stable over the sequence
  std::optional<Box> box;                     ///< upper-body box, pixels
  std::optional<Eigen::Vector3d> position_m;  ///< torso centre in G, metres
  /// Out of the evaluation's scope (e.g. too far, cut by the border): an estimate matching it
  /// is neither a true nor a false positive, and missing it is not a miss.
  bool ignore = false;
};

/// One estimate of one frame.
struct EvalEstimate {
  Box box;             ///< pixels
  double score = 0.0;  ///< confidence, larger = more certain (orders estimates for AP)
  int track_id = 0;    ///< for identity switches; 0 = no identity
  std::optional<Eigen::Vector3d> position_m;  ///< torso centre in G, metres
};

struct MatchParams {
  double min_iou = 0.5;               ///< boxes match at IoU >= this
  double max_floor_distance_m = 0.3;  ///< without a truth box: floor (x, y) within this
  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// Greedy one-to-one matching (docs/formats.md): every allowed (truth, estimate) pair, by IoU
/// descending (pairs matched by floor distance, for truths without a box, rank after every box
/// pair, nearest first), is taken when neither is taken yet. Returns (truth index, estimate
/// index) pairs in the order taken. Throws InvalidParams for invalid params.
std::vector<std::pair<std::size_t, std::size_t>> match_greedy(
    const std::vector<EvalTruth>& truths, const std::vector<EvalEstimate>& estimates,
    const MatchParams& params = {});

/// Average precision, all-point interpolation: `hits` are (score, true positive?) of every
/// estimate of a whole evaluation, `positives` the number of ground-truth persons. Estimates are
/// ranked by score (descending; ties keep their order); precision is made monotone
/// (p(r) = max precision at recall >= r) and integrated over the recall steps. 0 when
/// positives == 0.
double average_precision(std::vector<std::pair<double, bool>> hits, std::size_t positives);

/// What an evaluation found.
struct DetectionMetrics {
  std::size_t frames = 0;          ///< frames evaluated
  std::size_t truths = 0;          ///< ground-truth persons in scope
  std::size_t ignored_truths = 0;  ///< out of scope (EvalTruth::ignore)
  std::size_t estimates = 0;       ///< estimates counted (those matching ignored truths are not)
  std::size_t true_positives = 0;
  std::size_t false_positives = 0;
  std::size_t false_negatives = 0;
  double recall = 0.0;             ///< TP / truths (0 without truths)
  double precision = 0.0;          ///< TP / estimates (1 without estimates)
  double average_precision = 0.0;  ///< all-point AP over estimate scores
  double false_positives_per_100_frames = 0.0;
  /// Floor (x, y) distance of matched persons where both have a position, metres.
  std::size_t position_pairs = 0;
  double mean_position_error_m = 0.0;
  double max_position_error_m = 0.0;
  /// A matched truth whose track id differs from the one it last matched (CLEAR MOT).
  std::size_t id_switches = 0;
};

/// Accumulates frames of one sequence (in frame order, for identity switches).
class DetectionEvaluator {
 public:
  /// Throws InvalidParams for invalid params.
  explicit DetectionEvaluator(const MatchParams& params = {});
  /// Scores one frame; returns the matched (truth index, estimate index) pairs.
  std::vector<std::pair<std::size_t, std::size_t>> add_frame(
      const std::vector<EvalTruth>& truths, const std::vector<EvalEstimate>& estimates);
  DetectionMetrics metrics() const;

 private:
  MatchParams params_;
  DetectionMetrics m_;
  double position_error_sum_m_ = 0.0;
  std::vector<std::pair<double, bool>> hits_;
  std::map<int, int> last_track_of_truth_;
};

}  // namespace orient
