#include "orient/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <utility>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/hog_regressor.hpp"
#include "orient/profile_regressor.hpp"

namespace orient {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

class PipelineImpl final : public Pipeline {
 public:
  PipelineImpl(const PipelineParams& p, const Camera& camera, DetectorModel model,
               std::shared_ptr<const OrientationRegressor> regressor)
      : p_(p), camera_(camera), regressor_(std::move(regressor)) {
    HogDepthDetectorParams dp = p.detector;
    dp.layout = model.layout();
    detector_ = HogDepthDetector::create(dp, std::move(model));
    tracker_ = BoxTracker::create(p.tracker, camera);
    if (p.use_face_cue && regressor_) face_ = FaceCue::create(p.face);
  }

  PipelineStep process(const DepthFrame& frame) override {
    const auto start = std::chrono::steady_clock::now();
    PipelineStep step;
    auto t0 = start;
    step.detections = detector_->detect(frame, camera_);
    step.timings.detector_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    const std::vector<Track> tracks = tracker_->update(step.detections, frame.timestamp_s, &frame);
    step.timings.tracker_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();

    std::map<int, std::unique_ptr<OrientationTracker>> alive;
    step.result.frame = frame.number;
    step.result.timestamp_s = frame.timestamp_s;
    for (const Track& t : tracks) {
      std::unique_ptr<OrientationTracker> filter;
      if (regressor_) {
        auto it = orientation_.find(t.id);
        filter = it != orientation_.end() ? std::move(it->second)
                                          : OrientationTracker::create(p_.orientation);
      }
      if (t.confirmed) step.result.persons.push_back(person(t, frame, filter.get(), step));
      if (filter) alive.emplace(t.id, std::move(filter));
    }
    orientation_ = std::move(alive);  // a track's filter goes with the track
    step.timings.orientation_ms = ms_since(t0);
    step.timings.total_ms = ms_since(start);
    return step;
  }

  void reset() override {
    tracker_->reset();
    orientation_.clear();
  }

 private:
  // `filter` is null without a regressor: box and position only.
  PersonEstimate person(const Track& t, const DepthFrame& frame, OrientationTracker* filter,
                        PipelineStep& step) const {
    PersonEstimate out;
    out.track_id = t.id;
    out.target = t.target;
    out.bbox = t.box;
    out.position_m = t.position_m;
    out.speed_mps = t.velocity_mps.head<2>().norm();
    if (!filter) return out;
    std::optional<OrientationEstimate> measured;
    // The regressor looks at this frame's detection, not the filtered box: the filter lags a
    // person who moves or turns, and a crop off the body reads the wrong way. A coasting track
    // has nothing new to look at.
    if (t.detection >= 0) {
      const Box& seen = step.detections[static_cast<std::size_t>(t.detection)].box;
      measured = regressor_->estimate(frame, camera_, seen);
    }
    if (measured && face_ && std::abs(measured->orientation_deg) > 90.0) {
      // Depth alone confuses facing the camera with facing away; a face settles it.
      const std::optional<bool> facing =
          face_->facing_camera(frame, step.detections[static_cast<std::size_t>(t.detection)].box);
      if (facing && *facing) {
        measured->orientation_deg = wrap_deg(measured->orientation_deg + 180.0);
        step.face_flipped.push_back(t.id);
      }
    }
    // The walking direction from the track's positions over 0.2 s (000 Eqs. 5-6), not from the
    // box filter's rates: those under-read the depth rate of a person walking diagonally away
    // (walk-diamond: theta 16 deg off on average, fused MAAE 13.4 deg; from positions 10.7).
    const OrientationState s =
        filter->update(frame.timestamp_s, measured, t.position_m.head<2>(), std::nullopt);
    out.orientation_deg = s.orientation_deg;
    out.orientation_std_deg = s.std_deg;
    out.measured_orientation_deg = s.measured_orientation_deg;
    out.walking_direction_deg = s.walking_direction_deg;
    out.speed_mps = s.speed_mps;
    return out;
  }

  PipelineParams p_;
  Camera camera_;
  std::shared_ptr<const OrientationRegressor> regressor_;
  std::unique_ptr<HogDepthDetector> detector_;
  std::unique_ptr<BoxTracker> tracker_;
  std::unique_ptr<FaceCue> face_;
  std::map<int, std::unique_ptr<OrientationTracker>> orientation_;
};

}  // namespace

std::unique_ptr<OrientationRegressor> load_orientation_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path, "cannot open for reading");
  std::string magic;
  std::getline(in, magic);
  if (magic == "orient-orientation-hog") return HogRegressor::load(path);
  if (magic == "orient-orientation-profile") return ProfileRegressor::load(path);
  throw BadInput(path,
                 "not an orient orientation model (first line must be "
                 "'orient-orientation-hog' or 'orient-orientation-profile')");
}

void PipelineParams::validate() const {
  detector.validate();
  tracker.validate();
  orientation.validate();
  if (use_face_cue) face.validate();
}

std::unique_ptr<Pipeline> Pipeline::create(const PipelineParams& params, const Camera& camera,
                                           DetectorModel detector,
                                           std::shared_ptr<const OrientationRegressor> regressor) {
  params.validate();
  camera.validate();
  return std::make_unique<PipelineImpl>(params, camera, std::move(detector), std::move(regressor));
}

}  // namespace orient
