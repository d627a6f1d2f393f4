#pragma once
// What eval-detect, eval and demo share: the scope of an evaluation, how detection figures are
// printed and written as JSON, and the whole-pipeline evaluation of a folder.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "detect_run.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/evaluation.hpp"
#include "orient/labels.hpp"

namespace orient::cli {

/// The evaluation's scope: people 1.0-4.0 m ahead whose upper-body box the view does not cut
/// (truncated_view, orient/orientation.hpp: the image border and the sensor's bands without
/// depth at its sides) and whose torso the frame shows at least half of (not hidden behind
/// somebody in front).
struct EvalScope {
  double min_distance_m = 1.0;
  double max_distance_m = 4.0;
  double min_visible_fraction = 0.5;
};

/// The frame's labelled people as evaluation truths, those out of `scope` marked ignored.
std::vector<EvalTruth> truths_of(const FrameLabel& label, const DepthFrame& frame,
                                 const Camera& camera, const EvalScope& scope);

/// Detection figures as JSON (with or without AP) and as the text block the commands print.
nlohmann::json metrics_json(const DetectionMetrics& m, bool with_ap);
void print_metrics(const std::string& title, const DetectionMetrics& m, bool with_ap,
                   bool with_ids);

/// What `eval` measures on one labelled folder.
struct EvalReport {
  std::size_t frames = 0;
  std::size_t labelled = 0;
  DetectionMetrics detection;  ///< reported persons (confirmed tracks)
  OrientationMetrics fused;    ///< the tracked and fused orientation
  OrientationMetrics measured;  ///< each frame's regressor output
  /// The walking direction theta of matched people labelled walking at >= the orientation
  /// tracker's min_speed_mps (truth:
  /// their labelled positions' velocity over +-0.1 s, in W when the labels have world positions,
  /// else in G), and psi_W of matched people with a labelled world yaw.
  OrientationMetrics walking;
  OrientationMetrics world_yaw;
  /// Floor (x, y) distance between estimated and labelled world positions of matched people.
  std::size_t world_pairs = 0;
  double mean_world_error_m = 0.0;
  PipelineTimings mean_ms;     ///< per frame
  /// Matched person-frames whose regressor angle the face cue turned by 180 degrees, and how
  /// many of those turns made it wrong (more than 90 degrees from the truth).
  std::size_t face_flips = 0;
  std::size_t face_flips_wrong = 0;
  std::vector<std::string> plots;  ///< PNGs written
};

/// Called for every frame with the pipeline's step and the frame's labels (null: unlabelled).
using EvalFrameCallback =
    std::function<void(const DepthFrame&, const PipelineStep&, const FrameLabel*)>;

/// Runs the pipeline over a labelled folder and scores it (EvalScope); writes confusion.png and
/// orientation.png to plots_dir unless it is empty. Fills in the model paths in `options`.
/// Throws BadInput for a folder without labels or whose labels match no frame.
EvalReport evaluate_folder(const std::string& dir, PipelineOptions& options,
                           const std::string& plots_dir, const GlobalOptions& g,
                           const EvalFrameCallback& on_frame = {});
void print_report(const EvalReport& r, const PipelineOptions& options);

}  // namespace orient::cli
