#pragma once
// What `detect` and `eval-detect` share: the default model's location, the options that build
// the detector and tracker, and the per-frame pipeline (detector, box tracker, positions) whose
// output is one run-output FrameResult per frame.

#include <memory>
#include <string>
#include <vector>

#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/detector.hpp"
#include "orient/results.hpp"
#include "orient/tracker.hpp"

namespace CLI {
class App;
}

namespace orient::cli {

/// The default detector model: detector.model in the first existing of $ORIENT_MODEL_DIR, the
/// installed data folder and the source tree's models/ (the source tree's path when none exists,
/// so that the error names it).
std::string default_detector_model_path();

/// Options of the detection pipeline, shared by detect and eval-detect.
struct DetectOptions {
  std::string model;             ///< empty = default_detector_model_path()
  std::string search = "depth";  ///< "depth" or "multiscale"
  int min_hits = BoxTrackerParams{}.min_hits;
  std::string overlay_dir;  ///< empty = no overlay PNGs
};

/// Adds --model, --search, --min-hits and --overlay to `cmd`.
void add_detect_options(CLI::App& cmd, DetectOptions& o);

/// One frame through the pipeline.
struct DetectStep {
  std::vector<Detection> detections;  ///< the detector's output, best first
  std::vector<Track> tracks;          ///< every track after the update (tentative included)
  FrameResult result;                 ///< confirmed tracks as run output
  double detect_ms = 0.0;             ///< wall time of the detector
  double track_ms = 0.0;              ///< wall time of the tracker update and positions
};

/// Detector + BoxTracker over one camera's frames.
class DetectPipeline {
 public:
  /// Loads the model (BadInput naming the file when it is missing or corrupt) and creates the
  /// stages.
  DetectPipeline(const DetectOptions& options, const Camera& camera);
  DetectStep process(const DepthFrame& frame);
  const std::string& model_path() const { return model_path_; }

 private:
  std::string model_path_;
  Camera camera_;
  std::unique_ptr<HogDepthDetector> detector_;
  std::unique_ptr<BoxTracker> tracker_;
};

/// The colourised depth of `frame` with `result`'s persons drawn (track id; the target in green),
/// written as overlay_dir/<frame number>.png (the folder is created). Throws BadInput when the
/// PNG cannot be written.
void write_overlay(const std::string& overlay_dir, const DepthFrame& frame,
                   const FrameResult& result, const std::vector<Box>& truth_boxes = {});

}  // namespace orient::cli
