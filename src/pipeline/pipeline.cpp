#include "orient/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <utility>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/position.hpp"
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
    if (last_timestamp_s_ && frame.timestamp_s < *last_timestamp_s_) {
      reset();
      step.restarted = true;
    }
    last_timestamp_s_ = frame.timestamp_s;
    if (p_.use_poses && frame.world_from_camera)
      world_from_ground_ = world_from_ground(*frame.world_from_camera, camera_.ground);
    auto t0 = start;
    step.detections = detector_->detect(frame, camera_);
    step.timings.detector_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    const std::vector<Track> tracks = tracker_->update(step.detections, frame.timestamp_s, &frame);
    step.timings.tracker_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();

    std::map<int, PersonFilters> alive;
    step.result.frame = frame.number;
    step.result.timestamp_s = frame.timestamp_s;
    for (const Track& t : tracks) {
      auto it = filters_.find(t.id);
      PersonFilters f = it != filters_.end() ? std::move(it->second) : new_filters();
      if (t.reported()) step.result.persons.push_back(person(t, frame, f, step));
      alive.emplace(t.id, std::move(f));
    }
    filters_ = std::move(alive);  // a track's filters go with the track
    step.timings.orientation_ms = ms_since(t0);
    step.timings.total_ms = ms_since(start);
    return step;
  }

  void reset() override {
    tracker_->reset();
    filters_.clear();
    world_from_ground_.reset();
    last_timestamp_s_.reset();
  }

 private:
  // One person's filters beyond the box tracker's; orientation is null without a regressor,
  // world null until the frames carry poses.
  struct PersonFilters {
    std::unique_ptr<OrientationTracker> orientation;
    std::unique_ptr<WorldTracker> world;
  };

  PersonFilters new_filters() const {
    PersonFilters f;
    if (regressor_) f.orientation = OrientationTracker::create(p_.orientation);
    return f;
  }

  PersonEstimate person(const Track& t, const DepthFrame& frame, PersonFilters& f,
                        PipelineStep& step) const {
    PersonEstimate out;
    out.track_id = t.id;
    out.target = t.target;
    out.bbox = t.box;
    out.position_m = t.position_m;
    out.speed_mps = t.velocity_mps.head<2>().norm();
    const Detection* seen =
        t.detection >= 0 ? &step.detections[static_cast<std::size_t>(t.detection)] : nullptr;

    // The floor frame the person's motion is filtered in: G, or W with camera poses.
    Eigen::Vector2d floor_position = t.position_m.head<2>();
    double heading_deg = 0.0;  // G's x axis in the floor frame
    if (world_from_ground_) {
      if (!f.world) f.world = WorldTracker::create(p_.world);
      std::optional<Eigen::Vector3d> measured_w;
      if (seen)
        measured_w = *world_from_ground_ *
                     torso_centre_g(seen->box, seen->depth_m, camera_, p_.tracker.position);
      if (const std::optional<WorldState> w = f.world->update(frame.timestamp_s, measured_w)) {
        out.world_position_m = w->position_m;
        out.position_m = world_from_ground_->inverse() * w->position_m;
        out.speed_mps = w->velocity_mps.head<2>().norm();
        floor_position = w->position_m.head<2>();
        heading_deg = ground_heading_in_world_deg(*world_from_ground_);
      }
    }
    if (!f.orientation) return out;

    std::optional<OrientationEstimate> measured;
    // The regressor looks at this frame's detection, not the filtered box: the filter lags a
    // person who moves or turns, and a crop off the body reads the wrong way. A coasting track
    // has nothing new to look at.
    if (seen) measured = regressor_->estimate(frame, camera_, seen->box);
    if (measured && face_ && std::abs(measured->orientation_deg) > 90.0) {
      // Depth alone confuses facing the camera with facing away; a face settles it.
      const std::optional<bool> facing = face_->facing_camera(frame, seen->box);
      if (facing && *facing) {
        measured->orientation_deg = wrap_deg(measured->orientation_deg + 180.0);
        step.face_flipped.push_back(t.id);
      }
    }
    if (measured) measured->orientation_deg = wrap_deg(measured->orientation_deg + heading_deg);
    // The walking direction from the person's positions over 0.2 s (000 Eqs. 5-6), not from the
    // box filter's rates: those under-read the depth rate of a person walking diagonally away
    // (walk-diamond: theta 16 deg off on average, fused MAAE 13.4 deg; from positions 10.7).
    const OrientationState s =
        f.orientation->update(frame.timestamp_s, measured, floor_position, std::nullopt);
    const auto to_ground = [&](const std::optional<double>& a) -> std::optional<double> {
      if (!a) return std::nullopt;
      return wrap_deg(*a - heading_deg);
    };
    out.orientation_deg = to_ground(s.orientation_deg);
    out.orientation_std_deg = s.std_deg;
    out.measured_orientation_deg = to_ground(s.measured_orientation_deg);
    out.walking_direction_deg = to_ground(s.walking_direction_deg);
    out.speed_mps = s.speed_mps;
    if (out.world_position_m && s.orientation_deg)
      out.world_yaw_deg = wrap_deg(*s.orientation_deg - 90.0);  // psi_W = alpha_W - 90
    return out;
  }

  PipelineParams p_;
  Camera camera_;
  std::shared_ptr<const OrientationRegressor> regressor_;
  std::unique_ptr<HogDepthDetector> detector_;
  std::unique_ptr<BoxTracker> tracker_;
  std::unique_ptr<FaceCue> face_;
  std::map<int, PersonFilters> filters_;
  /// T_W_G of the latest frame with a pose (held through frames without one).
  std::optional<Eigen::Isometry3d> world_from_ground_;
  std::optional<double> last_timestamp_s_;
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
  world.validate();
}

std::unique_ptr<Pipeline> Pipeline::create(const PipelineParams& params, const Camera& camera,
                                           DetectorModel detector,
                                           std::shared_ptr<const OrientationRegressor> regressor) {
  params.validate();
  camera.validate();
  return std::make_unique<PipelineImpl>(params, camera, std::move(detector), std::move(regressor));
}

}  // namespace orient
