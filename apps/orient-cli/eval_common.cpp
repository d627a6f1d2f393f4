#include "eval_common.hpp"

#include <fmt/format.h>

#include <iostream>

#include "orient/box.hpp"
#include "orient/orientation.hpp"

namespace orient::cli {

std::vector<EvalTruth> truths_of(const FrameLabel& label, const DepthFrame& frame,
                                 const Camera& camera, const EvalScope& scope) {
  std::vector<EvalTruth> out;
  for (const PersonLabel& p : label.persons) {
    EvalTruth& t = out.emplace_back();
    t.id = p.id;
    t.box = p.bbox;
    t.position_m = p.position_m;
    if (p.position_m)
      t.ignore =
          p.position_m->y() < scope.min_distance_m || p.position_m->y() > scope.max_distance_m;
    if (p.bbox && truncated_view(frame, *p.bbox))
      t.ignore = true;
    if (p.bbox && p.position_m &&
        visible_fraction(frame, camera, *p.bbox, *p.position_m) < scope.min_visible_fraction)
      t.ignore = true;
  }
  return out;
}

nlohmann::json metrics_json(const DetectionMetrics& m, bool with_ap) {
  nlohmann::json j = {
      {"truths", m.truths},
      {"ignored_truths", m.ignored_truths},
      {"estimates", m.estimates},
      {"true_positives", m.true_positives},
      {"false_positives", m.false_positives},
      {"false_negatives", m.false_negatives},
      {"mislocalised", m.mislocalised},
      {"mean_iou", m.mean_iou},
      {"recall", m.recall},
      {"precision", m.precision},
      {"false_positives_per_100_frames", m.false_positives_per_100_frames},
      {"position_pairs", m.position_pairs},
      {"mean_position_error_m",
       m.position_pairs ? nlohmann::json(m.mean_position_error_m) : nlohmann::json()},
      {"max_position_error_m",
       m.position_pairs ? nlohmann::json(m.max_position_error_m) : nlohmann::json()},
      {"id_switches", m.id_switches}};
  if (with_ap) j["average_precision"] = m.average_precision;
  return j;
}

void print_metrics(const std::string& title, const DetectionMetrics& m, bool with_ap,
                   bool with_ids) {
  std::cout << title << "\n"
            << fmt::format("  recall:          {:.2f} % ({} of {} persons; {} out of scope)\n",
                           100.0 * m.recall, m.true_positives, m.truths, m.ignored_truths)
            << fmt::format("  precision:       {:.2f} % ({} of {} estimates)\n",
                           100.0 * m.precision, m.true_positives, m.estimates);
  if (with_ap) std::cout << fmt::format("  AP@0.5:          {:.4f}\n", m.average_precision);
  std::cout << fmt::format("  FP / 100 frames: {:.2f} ({} false positives, {} of them on a person)\n",
                           m.false_positives_per_100_frames, m.false_positives, m.mislocalised)
            << fmt::format("  mean IoU:        {:.3f} (true positives)\n", m.mean_iou);
  if (m.position_pairs > 0)
    std::cout << fmt::format(
        "  position error:  mean {:.1f} cm, max {:.1f} cm (floor x, y; {} matches)\n",
        100.0 * m.mean_position_error_m, 100.0 * m.max_position_error_m, m.position_pairs);
  if (with_ids) std::cout << fmt::format("  id switches:     {}\n", m.id_switches);
}

}  // namespace orient::cli
