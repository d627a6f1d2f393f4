#include "orient/sim/scenario.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "orient/angles.hpp"
#include "orient/dataset.hpp"
#include "orient/error.hpp"
#include "orient/sim/body.hpp"
#include "orient/sim/motion.hpp"
#include "orient/sim/render.hpp"
#include "orient/sim/scene.hpp"

namespace orient::sim {
namespace {

// splitmix64: independent, platform-stable seeds for (seed, index, ...) tuples.
std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
bool chance(std::mt19937_64& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }

// Yaw psi in G (= W of a static camera) of a body whose orientation relative to the camera is alpha.
double yaw_for_orientation(double alpha_deg) { return wrap_deg(alpha_deg - 90.0); }

Subject subject_for(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return random_subject(rng);
}

// One person at one instant.
struct PersonNow {
  int id = 1;
  Subject subject;
  MotionSample motion;
};

// Where everything is at one frame. The rig is the ground frame of view 0 in W.
struct Snapshot {
  int scene_key = 0;
  std::vector<PersonNow> persons;
  Eigen::Isometry3d world_from_rig = Eigen::Isometry3d::Identity();
};

// How one scenario places its scene, people and camera rig, frame by frame.
struct Script {
  int natural_frames = 0;
  bool moving_rig = false;
  std::function<SceneParams(int scene_key)> scene_params;
  std::function<Snapshot(int index)> snapshot;
};

Eigen::Isometry3d planar_pose(double x, double y, double yaw_deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(deg2rad(yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

MotionSample standing_sample(const Subject& s, const Eigen::Vector2d& xy, double alpha_deg,
                             int gesture, std::uint64_t seed) {
  StandingParams sp;
  sp.floor_xy = xy;
  sp.yaw_deg = yaw_for_orientation(alpha_deg);
  sp.gesture = gesture;
  sp.seed = seed;
  std::mt19937_64 rng(seed);
  return make_standing(s, sp)->sample(uniform(rng, 0.0, sp.duration_s));
}

// ---- the scenarios -----------------------------------------------------------------------------

SceneParams room_clear_of(std::vector<ClearZone> zones) {
  SceneParams p;
  p.keep_clear = std::move(zones);
  return p;
}

// The 000 protocol: 12 orientations x 4 distances per subject, standing, fully in view.
Script static_script(std::uint64_t seed) {
  constexpr std::array<double, 4> kDistances = {1.5, 2.0, 2.5, 3.0};
  constexpr int kPerSubject = kNumOrientationClasses * static_cast<int>(kDistances.size());
  Script s;
  s.natural_frames = 6 * kPerSubject;
  s.scene_params = [](int) {
    return room_clear_of({{{0.0, 1.2}, {0.0, 3.3}, 0.6}});
  };
  s.snapshot = [=](int i) {
    Snapshot snap;
    snap.scene_key = i / kPerSubject;
    const int rem = i % kPerSubject;
    std::mt19937_64 rng(mix(seed, 1000 + i));
    PersonNow p;
    p.subject = subject_for(mix(seed, snap.scene_key));
    const Eigen::Vector2d xy(uniform(rng, -0.08, 0.08), kDistances[rem / kNumOrientationClasses]);
    p.motion = standing_sample(p.subject, xy, class_angle_deg(rem % kNumOrientationClasses), 0,
                               mix(seed, 2000 + i));
    snap.persons.push_back(std::move(p));
    return snap;
  };
  return s;
}

// The continuous-angle target set: one standing subject at a random orientation and floor spot
// (1.5-3.5 m ahead, up to 1.2 m aside but fully in view), a new spot and angle every few frames
// (sway between them), one room per subject.
Script continuous_script(std::uint64_t seed, const PinholeCamera& cam, double fps) {
  constexpr int kFramesPerPose = 4, kPerSubject = 48;
  const double tan_half_fov = 0.5 * cam.width / cam.fx;
  Script s;
  s.natural_frames = 6 * kPerSubject;
  s.scene_params = [](int) { return room_clear_of({{{-1.2, 2.5}, {1.2, 2.5}, 1.1}}); };
  s.snapshot = [=](int i) {
    Snapshot snap;
    snap.scene_key = i / kPerSubject;
    const int pose = i / kFramesPerPose;
    std::mt19937_64 rng(mix(seed, 1000 + pose));
    PersonNow p;
    p.subject = subject_for(mix(seed, snap.scene_key));
    const double y = uniform(rng, 1.5, 3.5);
    const double max_x = std::min(1.2, y * tan_half_fov - 0.4);  // shoulders stay in view
    const Eigen::Vector2d xy(uniform(rng, -max_x, max_x), y);
    StandingParams sp;
    sp.floor_xy = xy;
    sp.yaw_deg = yaw_for_orientation(uniform(rng, -180.0, 180.0));
    sp.seed = mix(seed, 2000 + pose);
    const double t0 = uniform(rng, 0.0, sp.duration_s - 1.0);
    p.motion = make_standing(p.subject, sp)->sample(t0 + (i % kFramesPerPose) / fps);
    snap.persons.push_back(std::move(p));
    return snap;
  };
  return s;
}

// The 13 floor positions of the 000 document's Table 7.
Script position_grid_script(std::uint64_t seed) {
  static const std::vector<Eigen::Vector2d> kGrid = {
      {0, 1.5}, {0, 2},   {0, 2.5},    {0, 3},      {0.5, 2},    {0.5, 2.5}, {0.5, 3},
      {1, 2.5}, {1, 3},   {-0.5, 2},   {-0.5, 2.5}, {-0.5, 3},   {-1, 3}};
  const int per_subject = static_cast<int>(kGrid.size()) * 2;
  Script s;
  s.natural_frames = 4 * per_subject;
  s.scene_params = [](int) { return room_clear_of({{{-1.0, 1.3}, {1.0, 3.2}, 0.9}}); };
  s.snapshot = [=](int i) {
    Snapshot snap;
    snap.scene_key = i / per_subject;
    std::mt19937_64 rng(mix(seed, 1000 + i));
    PersonNow p;
    p.subject = subject_for(mix(seed, snap.scene_key));
    p.motion = standing_sample(p.subject, kGrid[(i % per_subject) / 2], uniform(rng, -180, 180), 0,
                               mix(seed, 2000 + i));
    snap.persons.push_back(std::move(p));
    return snap;
  };
  return s;
}

// One subject walking the 000 square or diamond (2 m sides, centre 2.5 m ahead), twice round.
Script pattern_walk_script(std::uint64_t seed, bool diamond, double fps) {
  std::mt19937_64 rng(mix(seed, 7));
  auto subject = std::make_shared<Subject>(subject_for(mix(seed, 0)));
  const Eigen::Vector2d centre(0.0, 2.5);
  const bool ccw = chance(rng, 0.5);
  const Path path = diamond ? diamond_path(centre, 0.0, 2.0, ccw, 2)
                            : square_path(centre, 0.0, 2.0, ccw, 2);
  WalkParams wp;
  wp.speed_mps = uniform(rng, 0.8, 1.3);
  wp.start_s = 0.5;
  wp.seed = mix(seed, 8);
  std::shared_ptr<const Behaviour> walk = make_walk(*subject, path, wp);
  Script s;
  s.natural_frames = static_cast<int>(std::ceil((walk->duration_s() + 0.5) * fps));
  s.scene_params = [=](int) {
    std::vector<ClearZone> zones;
    for (std::size_t k = 0; k + 1 < path.waypoints.size(); ++k)
      zones.push_back({path.waypoints[k], path.waypoints[k + 1], 0.6});
    return room_clear_of(zones);
  };
  s.snapshot = [=](int i) {
    Snapshot snap;
    PersonNow p;
    p.subject = *subject;
    p.motion = walk->sample(i / fps);
    snap.persons.push_back(std::move(p));
    return snap;
  };
  return s;
}

// People who walk, stand and turn together; several of them occlude each other.
struct Cast {
  std::vector<std::shared_ptr<const Subject>> subjects;
  std::vector<std::shared_ptr<const Behaviour>> behaviours;
};

// People keep out of each other's way: no two floor points (below the hips) come nearer than
// this during a clip. Shoulder to shoulder is about 0.45 m; nearer, two bodies would overlap.
constexpr double kMinSeparationM = 0.5;
constexpr int kCastDraws = 100;  // behaviours drawn for a person before the cast goes without

std::shared_ptr<const Behaviour> draw_behaviour(const Subject& subject, int kind,
                                                std::uint64_t seed, std::mt19937_64& rng,
                                                const Eigen::Vector2d& lo,
                                                const Eigen::Vector2d& hi) {
  const Eigen::Vector2d spot(uniform(rng, lo.x(), hi.x()), uniform(rng, lo.y(), hi.y()));
  if (kind <= 1) {
    WalkParams wp;
    wp.speed_mps = uniform(rng, 0.6, 1.5);
    wp.seed = seed;
    return make_walk(subject, random_walk_path(lo, hi, 8, rng), wp);
  }
  if (kind == 2) {
    TurningParams tp;
    tp.floor_xy = spot;
    tp.start_yaw_deg = uniform(rng, -180, 180);
    tp.turn_deg = uniform(rng, -360, 360);
    tp.rate_deg_s = uniform(rng, 30, 120);
    tp.start_s = uniform(rng, 0.0, 3.0);
    tp.seed = seed;
    return make_turning(subject, tp);
  }
  StandingParams sp;
  sp.floor_xy = spot;
  sp.yaw_deg = uniform(rng, -180, 180);
  sp.duration_s = 60.0;
  sp.seed = seed;
  return make_standing(subject, sp);
}

// Person k's behaviour is drawn again until it keeps kMinSeparationM from everybody before it
// over the clip's frames; a person for whom no draw does stays out of the cast.
Cast make_cast(std::uint64_t seed, int people, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
               int frames, double fps) {
  Cast cast;
  std::mt19937_64 rng(mix(seed, 11));
  std::vector<std::vector<Eigen::Vector2d>> tracks;  // the cast's floor points, frame by frame
  for (int k = 0; k < people; ++k) {
    auto subject = std::make_shared<const Subject>(subject_for(mix(seed, 100 + k)));
    const int kind = k == 0 ? 0 : static_cast<int>(uniform(rng, 0.0, 4.0));
    for (int draw = 0; draw < kCastDraws; ++draw) {
      auto b = draw_behaviour(*subject, kind, mix(seed, 200 + k), rng, lo, hi);
      std::vector<Eigen::Vector2d> track(static_cast<std::size_t>(frames));
      bool clear = true;
      for (int i = 0; i < frames && clear; ++i) {
        track[i] = b->state(i / fps).floor_xy;
        for (const auto& other : tracks) clear &= (track[i] - other[i]).norm() >= kMinSeparationM;
      }
      if (!clear) continue;
      cast.subjects.push_back(subject);
      cast.behaviours.push_back(std::move(b));
      tracks.push_back(std::move(track));
      break;
    }
  }
  return cast;
}

std::vector<PersonNow> cast_at(const Cast& cast, double t) {
  std::vector<PersonNow> out;
  for (std::size_t k = 0; k < cast.subjects.size(); ++k)
    out.push_back({static_cast<int>(k) + 1, *cast.subjects[k], cast.behaviours[k]->sample(t)});
  return out;
}

Script multi_person_script(std::uint64_t seed, double fps, int frames) {
  std::mt19937_64 rng(mix(seed, 5));
  const int people = 3 + static_cast<int>(uniform(rng, 0.0, 2.0));
  const Eigen::Vector2d lo(-1.6, 1.3), hi(1.6, 4.5);
  Script s;
  s.natural_frames = 300;
  const Cast cast = make_cast(seed, people, lo, hi, frames > 0 ? frames : s.natural_frames, fps);
  s.scene_params = [=](int) {
    SceneParams sp = room_clear_of({{{lo.x(), 2.9}, {hi.x(), 2.9}, 1.7}});
    sp.walk_area = {lo, hi};
    return sp;
  };
  s.snapshot = [=](int i) {
    Snapshot snap;
    snap.persons = cast_at(cast, i / fps);
    return snap;
  };
  return s;
}

// A robot driving and turning (translation <= 1 m/s, yaw rate <= 60 deg/s) among people.
Script moving_camera_script(std::uint64_t seed, double fps, int frames, bool still) {
  std::mt19937_64 rng(mix(seed, 6));
  const Eigen::Vector2d lo(-1.5, 1.8), hi(1.5, 4.5);
  const double ax = uniform(rng, 0.4, 0.8), ay = uniform(rng, 0.2, 0.5);
  const double px = uniform(rng, 7.0, 10.0), py = uniform(rng, 9.0, 12.0);
  const double yaw_amp = uniform(rng, 20.0, 35.0), yaw_period = uniform(rng, 4.0, 6.0);
  Script s;
  s.natural_frames = 300;
  const Cast cast = make_cast(seed, 2, lo, hi, frames > 0 ? frames : s.natural_frames, fps);
  s.moving_rig = true;
  s.scene_params = [=](int) {
    SceneParams sp = room_clear_of({{{-1.0, 0.0}, {1.0, 0.0}, 1.0}});
    sp.walk_area = {lo, hi};
    return sp;
  };
  s.snapshot = [=](int i) {
    const double t = i / fps, w = 2.0 * kPi;
    Snapshot snap;
    snap.persons = cast_at(cast, t);
    if (still) return snap;  // the rig's pose at t = 0: G = W
    // Rig yaw is measured from W's +y (the rig starts looking along +y, where G = W).
    snap.world_from_rig = planar_pose(ax * std::sin(w * t / px), ay * std::sin(w * t / py),
                                      yaw_amp * std::sin(w * t / yaw_period));
    return snap;
  };
  return s;
}

// Each subject holds each of the 10 gestures for a few frames, roughly toward the camera.
Script gestures_script(std::uint64_t seed) {
  constexpr int kFramesPerGesture = 3, kPerSubject = kNumGestures * kFramesPerGesture;
  Script s;
  s.natural_frames = 6 * kPerSubject;
  s.scene_params = [](int) { return room_clear_of({{{0.0, 1.6}, {0.0, 3.4}, 1.0}}); };
  s.snapshot = [=](int i) {
    Snapshot snap;
    snap.scene_key = i / kPerSubject;
    std::mt19937_64 rng(mix(seed, 1000 + i));
    PersonNow p;
    p.subject = subject_for(mix(seed, snap.scene_key));
    const int gesture = 1 + (i % kPerSubject) / kFramesPerGesture;
    const Eigen::Vector2d xy(uniform(rng, -0.4, 0.4), uniform(rng, 2.0, 3.0));
    p.motion = standing_sample(p.subject, xy, uniform(rng, -30, 30), gesture, mix(seed, 2000 + i));
    snap.persons.push_back(std::move(p));
    return snap;
  };
  return s;
}

// Rooms full of furniture and person-sized clutter, and nobody.
Script negatives_script() {
  Script s;
  s.natural_frames = 200;
  s.scene_params = [](int) {
    SceneParams p;
    p.min_clutter = 3;
    p.max_clutter = 7;
    p.furniture_probability = 0.8;
    p.camera_clearance_m = 0.9;
    return p;
  };
  s.snapshot = [](int i) {
    Snapshot snap;
    snap.scene_key = i / 10;
    return snap;
  };
  return s;
}

// The training mix: independent frames of random subjects, clothes, poses and rooms, at
// 1.0-4.0 m and any orientation; some people cut by the image border, some near the sensor,
// some with others around them.
Script train_script(std::uint64_t seed, const PinholeCamera& cam) {
  constexpr int kFramesPerScene = 20;
  const double half_fov_deg = rad2deg(std::atan2(0.5 * cam.width, cam.fx));
  Script s;
  s.natural_frames = 1000;
  s.scene_params = [](int) {
    SceneParams p;
    p.camera_clearance_m = 0.6;
    return p;
  };
  s.snapshot = [=](int i) {
    Snapshot snap;
    snap.scene_key = i / kFramesPerScene;
    std::mt19937_64 rng(mix(seed, 1000 + i));
    const int people = chance(rng, 0.3) ? (chance(rng, 0.3) ? 3 : 2) : 1;
    for (int k = 0; k < people; ++k) {
      PersonNow p;
      p.id = k + 1;
      p.subject = subject_for(mix(mix(seed, 3000 + i), k));
      const bool near = chance(rng, 0.03);
      const double dist = near ? uniform(rng, 0.4, 1.0) : uniform(rng, 1.0, 4.0);
      const double edge = chance(rng, 0.12) ? 1.15 : 0.9;  // some cut by the border
      const double bearing = deg2rad(uniform(rng, -edge, edge) * half_fov_deg);
      const Eigen::Vector2d xy(dist * std::tan(bearing), dist);
      const double alpha = uniform(rng, -180.0, 180.0);
      const double pick = uniform(rng, 0.0, 1.0);
      const std::uint64_t bseed = mix(seed, 5000 + 7 * i + k);
      if (pick < 0.45) {
        p.motion = standing_sample(p.subject, xy, alpha, 0, bseed);
      } else if (pick < 0.55) {
        p.motion = standing_sample(p.subject, xy, alpha, 1 + static_cast<int>(uniform(rng, 0, 10)),
                                   bseed);
      } else {
        // Mid-walk through xy: the path runs 4 m along the walking direction.
        const bool sideways = pick > 0.93;
        const double psi = yaw_for_orientation(alpha);
        WalkParams wp;
        wp.mode = sideways ? (chance(rng, 0.5) ? WalkMode::side_left : WalkMode::side_right)
                           : WalkMode::forward;
        wp.speed_mps = sideways ? uniform(rng, 0.3, 0.7) : uniform(rng, 0.5, 1.6);
        wp.seed = bseed;
        const double travel =
            deg2rad(psi + (wp.mode == WalkMode::side_left ? 90.0
                                                          : wp.mode == WalkMode::side_right ? -90.0
                                                                                            : 0.0));
        const Eigen::Vector2d dir(std::cos(travel), std::sin(travel));
        auto walk = make_walk(p.subject, straight_path(xy - 2.0 * dir, xy + 2.0 * dir), wp);
        p.motion = walk->sample(0.5 * walk->duration_s() + uniform(rng, -0.5, 0.5));
      }
      snap.persons.push_back(std::move(p));
    }
    return snap;
  };
  return s;
}

Script make_script(const ScenarioParams& p) {
  const std::string& n = p.name;
  if (n == "static") return static_script(p.seed);
  if (n == "continuous") return continuous_script(p.seed, p.pinhole, p.fps);
  if (n == "position-grid") return position_grid_script(p.seed);
  if (n == "walk-square") return pattern_walk_script(p.seed, false, p.fps);
  if (n == "walk-diamond") return pattern_walk_script(p.seed, true, p.fps);
  if (n == "multi-person") return multi_person_script(p.seed, p.fps, p.frames);
  if (n == "moving-camera") return moving_camera_script(p.seed, p.fps, p.frames, p.still_camera);
  if (n == "gestures") return gestures_script(p.seed);
  if (n == "negatives") return negatives_script();
  return train_script(p.seed, p.pinhole);
}

// ---- ground truth ------------------------------------------------------------------------------

struct ViewGeometry {
  Eigen::Isometry3d world_from_camera;
  Eigen::Isometry3d ground_from_world;
};

std::optional<PersonLabel> label_person(const PersonNow& p, const ViewGeometry& g,
                                        const PinholeCamera& cam, bool world_labels) {
  const Eigen::Isometry3d camera_from_world = g.world_from_camera.inverse();
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (const Eigen::Vector3d& pw : upper_body_points(p.subject, p.motion.state)) {
    const Eigen::Vector3d pc = camera_from_world * pw;
    if (pc.z() < 0.05) continue;
    const Eigen::Vector2d uv = cam.project(pc);
    u0 = std::min(u0, uv.x());
    v0 = std::min(v0, uv.y());
    u1 = std::max(u1, uv.x());
    v1 = std::max(v1, uv.y());
  }
  if (u1 < u0) return std::nullopt;
  const Box full{u0, v0, u1 - u0, v1 - v0};
  const Box box = intersect(full, Box{0, 0, static_cast<double>(cam.width),
                                      static_cast<double>(cam.height)});
  if (box.empty()) return std::nullopt;

  PersonLabel l;
  l.id = p.id;
  l.bbox = box;
  const Eigen::Vector3d torso_w = torso_centre(p.subject, p.motion.state);
  l.position_m = g.ground_from_world * torso_w;
  const Eigen::Vector2d face_w = facing_direction(p.subject, p.motion.state);
  const Eigen::Vector3d face_g = g.ground_from_world.linear() * Eigen::Vector3d(face_w.x(), face_w.y(), 0);
  l.orientation_deg = wrap_deg(rad2deg(std::atan2(face_g.x(), -face_g.y())));
  l.walking = p.motion.walking;
  if (world_labels) {
    l.world_position_m = torso_w;
    l.world_yaw_deg = wrap_deg(rad2deg(std::atan2(face_w.y(), face_w.x())));
  }
  const auto joints = body_joints(p.subject, p.motion.state);
  for (std::size_t j = 0; j < joints.size(); ++j)
    l.joints[kJointNames[j]] = g.ground_from_world * joints[j];
  l.gesture = p.motion.gesture;
  if (l.gesture && *l.gesture == 0) l.gesture.reset();
  return l;
}

// ---- the scenario --------------------------------------------------------------------------------

struct View {
  Camera camera;
  Eigen::Isometry3d rig_from_ground = Eigen::Isometry3d::Identity();  ///< this view's G in the rig
};

class ScenarioImpl final : public Scenario {
 public:
  explicit ScenarioImpl(const ScenarioParams& p)
      : params_(p), script_(make_script(p)), renderer_(Renderer::create(render_params(p))) {
    std::mt19937_64 rng(mix(p.seed, 3));
    const bool train = p.name == "train";
    const SensorKind kind =
        p.sensor ? *p.sensor
                 : (train ? std::array<SensorKind, 3>{SensorKind::kinect1, SensorKind::tof,
                                                      SensorKind::stereo}[p.seed % 3]
                          : SensorKind::kinect1);
    sensor_ = SensorModel::create(preset(kind));
    Camera cam;
    cam.pinhole = p.pinhole;
    cam.depth_scale = p.depth_scale;
    cam.fps = p.fps;
    cam.height_given = true;
    // Mounting: a robot's head or a tripod. Training stops at 12 deg down: steeper cuts most heads
    // at 1.5 m, and a cut head teaches the detector little.
    cam.ground.height_m = train ? uniform(rng, 0.8, 1.6) : uniform(rng, 1.1, 1.5);
    cam.ground.pitch_deg = train ? uniform(rng, -5.0, 12.0) : uniform(rng, -3.0, 8.0);
    // Round to what camera.yaml keeps, so a dataset read back is the dataset rendered.
    cam.ground.height_m = std::round(cam.ground.height_m * 1000.0) / 1000.0;
    cam.ground.pitch_deg = std::round(cam.ground.pitch_deg * 100.0) / 100.0;
    for (int v = 0; v < p.views; ++v) {
      View view;
      view.camera = cam;
      if (v > 0) {
        // Further cameras stand on a circle around the scene's centre, looking at it.
        const Eigen::Vector2d centre(0.0, 2.7);
        const double phi = deg2rad(-90.0 + 360.0 * v / p.views);
        const Eigen::Vector2d at = centre + 2.7 * Eigen::Vector2d(std::cos(phi), std::sin(phi));
        view.rig_from_ground = planar_pose(at.x(), at.y(), rad2deg(phi) + 90.0);
      }
      views_.push_back(view);
    }
  }

  const Camera& camera(int view) const override { return views_.at(view).camera; }
  int size() const override { return params_.frames > 0 ? params_.frames : script_.natural_frames; }
  int views() const override { return static_cast<int>(views_.size()); }
  bool has_poses() const override { return script_.moving_rig || views_.size() > 1; }

  SimFrame render(int index, int view) const override {
    if (index < 0 || index >= size()) throw InvalidParams("Scenario::render: index out of range");
    const View& v = views_.at(view);
    const Snapshot snap = script_.snapshot(index);
    const Eigen::Isometry3d world_from_ground = snap.world_from_rig * v.rig_from_ground;
    const ViewGeometry g{world_from_ground * v.camera.ground.ground_from_camera(),
                         world_from_ground.inverse()};
    const PinholeCamera& cam = v.camera.pinhole;

    Solids people;
    for (const PersonNow& p : snap.persons) {
      Solids body = body_solids(p.subject, p.motion.state, p.id);
      people.insert(people.end(), body.begin(), body.end());
    }
    const std::shared_ptr<const CachedScene> scene = cached_scene(snap.scene_key);
    RenderedFrame r;
    if (script_.moving_rig) {
      Solids all = scene->scene.solids;
      all.insert(all.end(), people.begin(), people.end());
      renderer_->render_into(all, cam, g.world_from_camera, r);
    } else {
      renderer_->render_over_into(background(*scene, view, g.world_from_camera), people, cam,
                                  g.world_from_camera, r);
    }

    SimFrame out;
    DepthFrame& f = out.frame;
    f.number = index;
    f.timestamp_s = index / params_.fps;
    f.depth = sensor_->apply(r, cam, mix(mix(params_.seed, 77), mix(index, view)));
    f.depth_scale = v.camera.depth_scale;
    f.depth = quantize_depth(f, v.camera.depth_scale);
    f.colour = r.colour;
    if (has_poses()) f.world_from_camera = g.world_from_camera;
    out.owner = r.owner;
    out.label.frame = index;
    for (const PersonNow& p : snap.persons)
      if (auto l = label_person(p, g, cam, has_poses())) out.label.persons.push_back(*l);
    return out;
  }

 private:
  struct CachedScene {
    Scene scene;
    mutable std::mutex mutex;
    mutable std::map<int, RenderedFrame> backgrounds;  ///< by view, for the static rig
  };

  static RenderParams render_params(const ScenarioParams& p) {
    RenderParams r;
    r.colour = p.colour;
    r.light_dir_w = Eigen::Vector3d(0.3, -0.4, 1.0);
    return r;
  }
  static SensorParams preset(SensorKind k) {
    switch (k) {
      case SensorKind::ideal: return SensorParams::ideal();
      case SensorKind::tof: return SensorParams::tof();
      case SensorKind::stereo: return SensorParams::stereo();
      case SensorKind::kinect1: break;
    }
    return SensorParams::kinect1();
  }

  // Scenes are built on first use and kept while recent: sequences use one, train many.
  std::shared_ptr<const CachedScene> cached_scene(int key) const {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    for (auto it = cache_.begin(); it != cache_.end(); ++it) {
      if (it->first == key) {
        cache_.splice(cache_.begin(), cache_, it);
        return cache_.front().second;
      }
    }
    auto c = std::make_shared<CachedScene>();
    c->scene = build_scene(script_.scene_params(key), mix(params_.seed, 500 + key));
    cache_.emplace_front(key, c);
    if (cache_.size() > 8) cache_.pop_back();
    return c;
  }

  const RenderedFrame& background(const CachedScene& c, int view,
                                  const Eigen::Isometry3d& world_from_camera) const {
    std::lock_guard<std::mutex> lock(c.mutex);
    auto it = c.backgrounds.find(view);
    if (it == c.backgrounds.end())
      it = c.backgrounds
               .emplace(view, renderer_->render(c.scene.solids, views_[view].camera.pinhole,
                                                world_from_camera))
               .first;
    return it->second;
  }

  ScenarioParams params_;
  Script script_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<SensorModel> sensor_;
  std::vector<View> views_;
  mutable std::mutex cache_mutex_;
  mutable std::list<std::pair<int, std::shared_ptr<CachedScene>>> cache_;
};

}  // namespace

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names = {
      "static",       "continuous", "position-grid", "walk-square", "walk-diamond",
      "multi-person", "moving-camera", "gestures",   "negatives",   "train"};
  return names;
}

void ScenarioParams::validate() const {
  const auto& names = scenario_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InvalidParams("scenario: unknown name '" + name + "' (one of: " + list + ")");
  }
  if (frames < 0) throw InvalidParams("frames must be >= 0 (0 = the scenario's own length)");
  if (views < 1 || views > 16) throw InvalidParams("views must be in 1..16");
  if (still_camera && name != "moving-camera")
    throw InvalidParams("still_camera applies to the moving-camera scenario only, not '" + name + "'");
  if (!(fps > 0.0 && std::isfinite(fps))) throw InvalidParams("fps must be positive");
  if (!(depth_scale > 0.0 && std::isfinite(depth_scale)))
    throw InvalidParams("depth_scale must be positive");
  pinhole.validate();
}

std::unique_ptr<Scenario> Scenario::create(const ScenarioParams& params) {
  params.validate();
  return std::make_unique<ScenarioImpl>(params);
}

namespace {

// Renders frames on `threads` workers and hands them to `sink` in index order, never holding
// more than a few frames in memory.
void render_in_order(const Scenario& scenario, int view_count, int threads,
                     const std::function<void(int, std::vector<SimFrame>&)>& sink) {
  const int n = scenario.size();
  const int window = 4 * threads;
  std::mutex m;
  std::condition_variable cv;
  std::map<int, std::vector<SimFrame>> done;
  std::exception_ptr failure;
  int next_to_render = 0, next_to_write = 0;
  auto worker = [&] {
    for (;;) {
      int i;
      {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return failure || next_to_render >= n ||
                                   next_to_render < next_to_write + window; });
        if (failure || next_to_render >= n) return;
        i = next_to_render++;
      }
      try {
        std::vector<SimFrame> frames;
        for (int v = 0; v < view_count; ++v) frames.push_back(scenario.render(i, v));
        std::lock_guard<std::mutex> lock(m);
        done.emplace(i, std::move(frames));
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!failure) failure = std::current_exception();
      }
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  try {
    while (next_to_write < n) {
      std::vector<SimFrame> frames;
      {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return failure || done.count(next_to_write); });
        if (failure) break;
        frames = std::move(done[next_to_write]);
        done.erase(next_to_write);
      }
      sink(next_to_write, frames);
      {
        std::lock_guard<std::mutex> lock(m);
        ++next_to_write;
      }
      cv.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(m);
    if (!failure) failure = std::current_exception();
  }
  cv.notify_all();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

std::vector<std::string> synthesize(const ScenarioParams& params, const std::string& out_dir,
                                    const SynthOptions& options) {
  params.validate();
  if (options.threads < 1) throw InvalidParams("threads must be >= 1");
  if (options.shard_frames < 1) throw InvalidParams("shard_frames must be >= 1");
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_empty(out_dir, ec) && !options.overwrite)
    throw BadInput(out_dir, "exists and is not empty; use --force");

  // `train` is written as shards, each its own scenario (seed, room mix, camera, sensor).
  std::vector<ScenarioParams> parts;
  std::vector<std::string> part_dirs;
  if (params.name == "train") {
    const int total = params.frames > 0 ? params.frames : 1000;
    const int shards = (total + options.shard_frames - 1) / options.shard_frames;
    for (int k = 0; k < shards; ++k) {
      ScenarioParams sp = params;
      sp.seed = mix(params.seed, 9000 + k);
      sp.frames = std::min(options.shard_frames, total - k * options.shard_frames);
      parts.push_back(sp);
      char name[32];
      std::snprintf(name, sizeof name, "shard-%03d", k);
      part_dirs.push_back((fs::path(out_dir) / name).string());
    }
  } else {
    parts.push_back(params);
    part_dirs.push_back(out_dir);
  }

  std::size_t total = 0, finished = 0;
  std::vector<std::unique_ptr<Scenario>> scenarios;
  for (const auto& sp : parts) {
    scenarios.push_back(Scenario::create(sp));
    total += static_cast<std::size_t>(scenarios.back()->size());
  }
  std::vector<std::string> written;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Scenario& sc = *scenarios[k];
    std::vector<std::unique_ptr<DatasetWriter>> writers;
    for (int v = 0; v < sc.views(); ++v) {
      const std::string dir =
          sc.views() > 1 ? (fs::path(part_dirs[k]) / ("view-" + std::to_string(v))).string()
                         : part_dirs[k];
      writers.push_back(std::make_unique<DatasetWriter>(dir, sc.camera(v), true, sc.has_poses()));
      written.push_back(dir);
    }
    render_in_order(sc, sc.views(), options.threads, [&](int, std::vector<SimFrame>& frames) {
      for (std::size_t v = 0; v < frames.size(); ++v)
        writers[v]->write(frames[v].frame, frames[v].label);
      ++finished;
      if (options.progress) options.progress(finished, total);
    });
  }
  return written;
}

}  // namespace orient::sim
