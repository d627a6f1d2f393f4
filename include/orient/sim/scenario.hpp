#pragma once
// Named, seeded simulated datasets: the worlds orient trains its models on and tests itself with.
// A Scenario renders frame i (depth, optional colour, camera pose, ground truth) as a pure
// function of (params, i), so frames can be rendered in any order and on several threads.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/labels.hpp"
#include "orient/sim/sensor.hpp"

namespace orient::sim {

/// The scenario names `Scenario::create` accepts, in the order `orient-cli synth --help` lists
/// them: static, continuous, position-grid, walk-square, walk-diamond, multi-person,
/// moving-camera, gestures, negatives, train.
const std::vector<std::string>& scenario_names();

struct ScenarioParams {
  std::string name = "static";
  std::uint64_t seed = 1;
  int frames = 0;  ///< 0 = the scenario's natural length; else exactly this many
  /// The depth sensor; empty = the scenario's default: kinect1, and for `train` a different
  /// sensor per shard (kinect1, tof, stereo in turn).
  std::optional<SensorKind> sensor;
  bool colour = false;         ///< render the registered colour image too
  PinholeCamera pinhole;       ///< intrinsics (default: Kinect v1 640x480, f = 525 px)
  double depth_scale = 0.001;  ///< metres per depth unit of the written 16-bit PNGs
  double fps = 30.0;
  int views = 1;  ///< calibrated cameras looking at one scene (multi-view)
  /// moving-camera only: the rig stays at its first pose while the people do exactly as with
  /// the moving rig (the still-camera reference for the same scenes).
  bool still_camera = false;
  /// Throws InvalidParams naming the field (unknown name, frames < 0, views < 1, ...).
  void validate() const;
};

/// One rendered frame of one view with its ground truth (positions and angles in that view's G).
struct SimFrame {
  DepthFrame frame;  ///< CV_16UC1 depth with depth_scale; colour when asked; world_from_camera
                     ///< set when the scenario has camera poses (moving camera, several views)
  FrameLabel label;
  cv::Mat owner;  ///< CV_16UC1 per pixel: 0 = scene or nothing, k = the person with label id k
};

class Scenario {
 public:
  static std::unique_ptr<Scenario> create(const ScenarioParams& params);
  virtual ~Scenario() = default;

  /// The camera of view v (intrinsics, depth scale, mounting height and pitch).
  virtual const Camera& camera(int view = 0) const = 0;
  virtual int size() const = 0;  ///< number of frames
  virtual int views() const = 0;
  /// True when frames carry camera poses T_W_C (then labels carry world position and yaw).
  virtual bool has_poses() const = 0;
  /// Renders frame `index` of view `view`. Thread-safe; the same (params, index) gives the same
  /// frame.
  virtual SimFrame render(int index, int view = 0) const = 0;

 protected:
  Scenario() = default;
};

/// How `synthesize` writes a scenario to disk.
struct SynthOptions {
  int threads = 2;  ///< frames rendered in parallel; output order and bytes do not depend on it
  bool overwrite = false;   ///< write into an existing non-empty folder
  int shard_frames = 1000;  ///< `train` only: frames per shard folder (each with its own camera)
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< optional, called in order
};

/// Renders `params` into `out_dir` as dataset folder(s) per docs/formats.md: one folder, or
/// out_dir/view-K per view, or out_dir/shard-NNN for `train` (each shard its own seed, scene,
/// camera mounting and sensor).
/// Frames are written as they are done. Returns the dataset folders written.
std::vector<std::string> synthesize(const ScenarioParams& params, const std::string& out_dir,
                                    const SynthOptions& options = {});

}  // namespace orient::sim
