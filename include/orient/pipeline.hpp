#pragma once
// The whole 000 pipeline for one camera: depth frame -> upper-body detector -> box tracker ->
// per person: orientation regressor (+ the face cue when a colour frame is there) ->
// orientation tracker fused with the walking direction -> one FrameResult (docs/formats.md).
// It only wires the stages; each stays usable on its own.

#include <memory>
#include <string>

#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/detector.hpp"
#include "orient/face_cue.hpp"
#include "orient/orientation.hpp"
#include "orient/orientation_tracker.hpp"
#include "orient/results.hpp"
#include "orient/tracker.hpp"
#include "orient/world_tracker.hpp"

namespace orient {

/// The regressor a model file describes, whatever its kind (read from its first line):
/// the default (orient/hog_regressor.hpp) or the 000 document's method
/// (orient/profile_regressor.hpp). Throws BadInput(path, reason) for a missing file, a file that
/// is no orient orientation model, or any error of the kind's own loader.
std::unique_ptr<OrientationRegressor> load_orientation_model(const std::string& path);

struct PipelineParams {
  /// The search and thresholds; its layout is taken from the detector model.
  HogDepthDetectorParams detector;
  BoxTrackerParams tracker;
  OrientationTrackerParams orientation;
  /// With a colour frame, a face found in a person's head region says they face the camera:
  /// a regressor angle pointing away (|alpha| > 90) is turned by 180 degrees.
  bool use_face_cue = true;
  FaceCueParams face;
  /// With camera poses (DepthFrame::world_from_camera), each person's position is filtered in
  /// the world frame W (orient/world_tracker.hpp) and their orientation and walking direction
  /// are tracked and fused in W, free of the camera's ego-motion (002 section 3.4); the output
  /// adds world_position_m and world_yaw_deg, and position_m, orientation_deg and
  /// walking_direction_deg are those of W brought back into this frame's G. A frame without a
  /// pose after frames with one holds the latest pose. false: poses are ignored and everything
  /// is filtered in G, as without poses (the image-frame baseline).
  bool use_poses = true;
  WorldTrackerParams world;
  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// Wall-clock milliseconds of each stage for the latest frame.
struct PipelineTimings {
  double detector_ms = 0.0;
  double tracker_ms = 0.0;
  double orientation_ms = 0.0;  ///< regressor, face cue and orientation trackers of every person
  double total_ms = 0.0;
};

/// What one frame gives beyond the run output, for evaluation and drawing.
struct PipelineStep {
  FrameResult result;                 ///< confirmed persons, as `orient-cli run` writes them
  std::vector<Detection> detections;  ///< the detector's raw output
  /// Track ids whose regressor angle the face cue turned by 180 degrees this frame.
  std::vector<int> face_flipped;
  /// This frame's timestamp is earlier than the previous frame's: a new recording, so every
  /// person was forgotten before it.
  bool restarted = false;
  PipelineTimings timings;
};

class Pipeline {
 public:
  /// A null `regressor` runs detection, tracking and positions only (orientation fields empty).
  /// Throws InvalidParams naming the field for invalid params or a camera that does not
  /// validate; BadInput when use_face_cue is set and the cascade cannot be loaded.
  static std::unique_ptr<Pipeline> create(const PipelineParams& params, const Camera& camera,
                                          DetectorModel detector,
                                          std::shared_ptr<const OrientationRegressor> regressor);
  virtual ~Pipeline() = default;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// One frame, in time order (an earlier timestamp starts a new sequence). Throws BadInput for
  /// an invalid frame or one whose size is not the camera's.
  virtual PipelineStep process(const DepthFrame& frame) = 0;
  /// Forgets every person.
  virtual void reset() = 0;

 protected:
  Pipeline() = default;
};

}  // namespace orient
