#pragma once
// What detect, run, eval-detect, eval and demo share: where the default models are, the options
// that build the pipeline, and the overlay drawing.

#include <memory>
#include <string>
#include <vector>

#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/pipeline.hpp"
#include "orient/results.hpp"

namespace CLI {
class App;
}

namespace orient::cli {

/// `file` (e.g. "detector.model") in the first existing of $ORIENT_MODEL_DIR, the installed
/// data folder and the source tree's models/ (the source tree's path when none exists, so that
/// the error names it).
std::string default_model_path(const std::string& file);

/// Options of the pipeline, shared by the commands that run it.
struct PipelineOptions {
  std::string model;              ///< detector model; empty = default_model_path("detector.model")
  std::string orientation_model;  ///< empty = default_model_path("orientation.model")
  std::string search = "depth";   ///< "depth" or "multiscale"
  int min_hits = BoxTrackerParams{}.min_hits;
  bool face_cue = true;     ///< use the Haar face cue on colour frames
  bool use_poses = true;    ///< filter people in W when frames carry camera poses
  std::string overlay_dir;  ///< empty = no overlay PNGs
};

/// Adds --model, --search, --min-hits and --overlay to `cmd`; with `orientation` also
/// --orientation-model and --no-face.
void add_pipeline_options(CLI::App& cmd, PipelineOptions& o, bool orientation);

/// The pipeline over `camera`'s frames, with the orientation stages when `orientation` is set
/// (else the orientation fields stay null). Loads the models (BadInput naming the file when one
/// is missing or corrupt) and fills in their paths in `o`.
std::unique_ptr<Pipeline> make_pipeline(PipelineOptions& o, const Camera& camera,
                                        bool orientation);

/// The colourised depth of `frame` with `result`'s persons drawn (track id; the target in green;
/// the orientation as an arrow and the walking direction as a thinner one), written as
/// overlay_dir/<frame number>.png (the folder is created). White boxes: `truth_boxes`. Throws
/// BadInput when the PNG cannot be written.
void write_overlay(const std::string& overlay_dir, const DepthFrame& frame,
                   const FrameResult& result, const std::vector<Box>& truth_boxes = {});
/// The same image, not written.
cv::Mat overlay_image(const DepthFrame& frame, const FrameResult& result,
                      const std::vector<Box>& truth_boxes = {});

}  // namespace orient::cli
