// The pipeline's stages one by one on fixed simulated frames, with the shipped models (PNG
// decode, box tracker, contours, orientation regressor, orientation tracker with fusion), and the
// whole pipeline's scaling: with 1-8 people in view, at 320x240 / 640x480 / 1280x720, and with
// the detector's depth-guided vs multi-scale search. One frame per iteration, no face cue (the
// frames have no colour), OpenCV on one thread.
// Run: taskset -c 1 build/bench/orient_bench --benchmark_filter='Stage|Scaling'

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "orient/angles.hpp"
#include "orient/contours.hpp"
#include "orient/dataset.hpp"
#include "orient/depth_frame.hpp"
#include "orient/depth_source.hpp"
#include "orient/hog_regressor.hpp"
#include "orient/orientation_tracker.hpp"
#include "orient/pipeline.hpp"
#include "orient/sim/body.hpp"
#include "orient/sim/render.hpp"
#include "orient/sim/scenario.hpp"
#include "orient/sim/scene.hpp"
#include "orient/sim/sensor.hpp"
#include "orient/tracker.hpp"
#include "pipeline_loop.hpp"

namespace {

using namespace orient;
namespace fs = std::filesystem;

using bench::kModels;

// Frames 60-89 of walk-square (seed 5: one walker in view by then, Kinect v1 noise) through a
// width x height camera with the 640x480 Kinect's field of view (f = 525 px x width / 640).
struct WalkFrames {
  Camera camera;
  std::vector<sim::SimFrame> frames;

  static const WalkFrames& get(int width = 640, int height = 480) {
    cv::setNumThreads(1);
    static std::map<std::pair<int, int>, WalkFrames> cache;
    const auto key = std::make_pair(width, height);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    sim::ScenarioParams p;
    p.name = "walk-square";
    p.seed = 5;
    p.frames = 90;
    p.pinhole.width = width;
    p.pinhole.height = height;
    p.pinhole.fx = p.pinhole.fy = 525.0 * width / 640.0;
    p.pinhole.cx = (width - 1) / 2.0;
    p.pinhole.cy = (height - 1) / 2.0;
    const auto scenario = sim::Scenario::create(p);
    WalkFrames w{scenario->camera(), {}};
    for (int i = 60; i < p.frames; ++i) w.frames.push_back(scenario->render(i));
    return cache.emplace(key, std::move(w)).first->second;
  }
};

// Frames with `people` standing in a room, 640x480, camera 1.2 m up and level: bearings spread
// evenly over +-26 degrees, alternately 3.2 and 4.4 m ahead (neighbours at one distance do not
// overlap; a farther one shows between two nearer), each turning 6 degrees a frame.
struct CrowdFrames {
  Camera camera;
  std::vector<DepthFrame> frames;

  static const CrowdFrames& get(int people) {
    cv::setNumThreads(1);
    static std::map<int, CrowdFrames> cache;
    if (auto it = cache.find(people); it != cache.end()) return it->second;
    CrowdFrames c;
    c.camera.ground.height_m = 1.2;
    c.camera.height_given = true;
    std::mt19937_64 rng(11);
    std::vector<sim::Subject> subjects;
    std::vector<Eigen::Vector2d> at;
    sim::SceneParams sp;
    sp.back_wall_min_m = 5.5;
    sp.side_wall_min_m = 3.0;
    for (int k = 0; k < people; ++k) {
      const double bearing = deg2rad(-26.0 + 52.0 * (k + 0.5) / people);
      const double y = k % 2 == 0 ? 3.2 : 4.4;
      at.emplace_back(y * std::tan(bearing), y);
      subjects.push_back(sim::random_subject(rng));
      sp.keep_clear.push_back({at.back(), at.back(), 0.5});
    }
    const sim::Scene scene = sim::build_scene(sp, 3);
    const auto renderer = sim::Renderer::create({});
    const auto sensor = sim::SensorModel::create(sim::SensorParams::kinect1());
    const Eigen::Isometry3d pose = c.camera.ground.ground_from_camera();  // W = G
    constexpr int kFrames = 20;
    for (int i = 0; i < kFrames; ++i) {
      sim::Solids solids = scene.solids;
      for (int k = 0; k < people; ++k) {
        sim::BodyState s;
        s.floor_xy = at[k];
        s.yaw_deg = wrap_deg(60.0 * k + 6.0 * i);
        s.pose = sim::rest_pose(subjects[k]);
        const sim::Solids body = sim::body_solids(subjects[k], s, k + 1);
        solids.insert(solids.end(), body.begin(), body.end());
      }
      DepthFrame f;
      f.number = i;
      f.timestamp_s = i / 30.0;
      f.depth = sensor->apply(renderer->render(solids, c.camera.pinhole, pose), c.camera.pinhole,
                              static_cast<std::uint64_t>(i));
      f.depth = quantize_depth(f, c.camera.depth_scale);
      f.depth_scale = c.camera.depth_scale;
      c.frames.push_back(std::move(f));
    }
    return cache.emplace(people, std::move(c)).first->second;
  }
};

std::shared_ptr<const OrientationRegressor> shipped_regressor() {
  static const std::shared_ptr<const OrientationRegressor> r =
      load_orientation_model(kModels + "orientation.model");
  return r;
}

// The whole pipeline over `frames` without the face cue, with the shipped regressor.
void run_pipeline(benchmark::State& state, const Camera& camera,
                  const std::vector<DepthFrame>& frames, const HogDepthDetectorParams& detector) {
  PipelineParams params;
  params.detector = detector;
  params.use_face_cue = false;
  bench::run_pipeline(state, camera, frames, params, shipped_regressor());
}

std::vector<DepthFrame> depth_of(const std::vector<sim::SimFrame>& frames) {
  std::vector<DepthFrame> out;
  for (const sim::SimFrame& f : frames) out.push_back(f.frame);
  return out;
}

// ---- the stages ------------------------------------------------------------------------------

// A folder of 30 walk-square frames written by synthesize (16-bit depth PNGs and colour PNGs),
// removed at exit.
struct PngFolder {
  std::string path;
  PngFolder() {
    path = (fs::temp_directory_path() / ("orient-stages-bench-" + std::to_string(::getpid())))
               .string();
    sim::ScenarioParams p;
    p.name = "walk-square";
    p.seed = 5;
    p.frames = 30;
    p.colour = true;
    sim::synthesize(p, path);
  }
  ~PngFolder() { fs::remove_all(path); }
  static const PngFolder& get() {
    static const PngFolder f;
    return f;
  }
};

// DepthSource::read: PNG decoding and validation of one frame (depth, or depth and colour).
void BM_StageDecodePng(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto source = open_depth_source(PngFolder::get().path, state.range(0) != 0);
  DepthFrame f;
  for (auto _ : state) {
    if (!source->read(f)) {
      source->seek(0);
      source->read(f);
    }
    benchmark::DoNotOptimize(f.depth.data);
  }
}
BENCHMARK(BM_StageDecodePng)->ArgName("colour")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The box tracker's update with the shipped detector's detections on the walk frames (with the
// frame: positions are measured from depth).
void BM_StageTracker(benchmark::State& state) {
  const WalkFrames& w = WalkFrames::get();
  HogDepthDetectorParams dp;
  const DetectorModel model = DetectorModel::load(kModels + "detector.model");
  dp.layout = model.layout();
  const auto detector = HogDepthDetector::create(dp, model);
  std::vector<std::vector<Detection>> detections;
  for (const sim::SimFrame& f : w.frames)
    detections.push_back(detector->detect(f.frame, w.camera));
  const auto tracker = BoxTracker::create({}, w.camera);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i % w.frames.size();
    benchmark::DoNotOptimize(
        tracker->update(detections[k], static_cast<double>(i++) / 30.0, &w.frames[k].frame)
            .data());
  }
}
BENCHMARK(BM_StageTracker)->Unit(benchmark::kMicrosecond);

// sensor_region on the walk frames (Kinect v1: bands without depth at the left, right and top).
void BM_StageSensorRegion(benchmark::State& state) {
  const WalkFrames& w = WalkFrames::get();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(sensor_region(w.frames[i++ % w.frames.size()].frame.depth));
}
BENCHMARK(BM_StageSensorRegion)->Unit(benchmark::kMicrosecond);

// Each walk frame's labelled person box (when in view), for the per-person stages.
std::vector<std::pair<const DepthFrame*, Box>> labelled_boxes(const WalkFrames& w) {
  std::vector<std::pair<const DepthFrame*, Box>> out;
  for (const sim::SimFrame& f : w.frames)
    for (const PersonLabel& p : f.label.persons)
      if (p.bbox) out.emplace_back(&f.frame, *p.bbox);
  return out;
}

// The 000 document's three depth profiles (the profile regressor's features).
void BM_StageContours(benchmark::State& state) {
  const WalkFrames& w = WalkFrames::get();
  const auto boxes = labelled_boxes(w);
  const auto extractor = ContourExtractor::create({});
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [frame, box] = boxes[i++ % boxes.size()];
    benchmark::DoNotOptimize(extractor->extract(*frame, w.camera, box));
  }
}
BENCHMARK(BM_StageContours)->Unit(benchmark::kMicrosecond);

// HogRegressor::estimate with the shipped models/orientation.model, one person.
void BM_StageRegressor(benchmark::State& state) {
  const WalkFrames& w = WalkFrames::get();
  const auto boxes = labelled_boxes(w);
  const auto regressor = HogRegressor::load(kModels + "orientation.model");
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [frame, box] = boxes[i++ % boxes.size()];
    benchmark::DoNotOptimize(regressor->estimate(*frame, w.camera, box));
  }
  state.counters["support_vectors"] = static_cast<double>(regressor->support_vectors());
}
BENCHMARK(BM_StageRegressor)->Unit(benchmark::kMicrosecond);

// The orientation tracker with fusion (one person walking in a circle at 1 m/s while the
// regressor reads their facing with noise).
void BM_StageOrientationTracker(benchmark::State& state) {
  const auto tracker = OrientationTracker::create();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 10.0);
  std::size_t i = 0;
  for (auto _ : state) {
    const double t = static_cast<double>(i++) / 30.0;
    const Eigen::Vector2d at(2.0 * std::cos(t / 2.0), 3.0 + 2.0 * std::sin(t / 2.0));
    const OrientationEstimate measured{wrap_deg(rad2deg(t / 2.0) + noise(rng)), 10.0, false};
    benchmark::DoNotOptimize(tracker->update(t, measured, at));
  }
}
BENCHMARK(BM_StageOrientationTracker)->Unit(benchmark::kMicrosecond);

// ---- the whole pipeline's scaling --------------------------------------------------------------

void BM_ScalingPeople(benchmark::State& state) {
  const CrowdFrames& c = CrowdFrames::get(static_cast<int>(state.range(0)));
  run_pipeline(state, c.camera, c.frames, {});
}
BENCHMARK(BM_ScalingPeople)->ArgName("people")->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(
    benchmark::kMillisecond);

void BM_ScalingResolution(benchmark::State& state) {
  const WalkFrames& w =
      WalkFrames::get(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  run_pipeline(state, w.camera, depth_of(w.frames), {});
}
BENCHMARK(BM_ScalingResolution)
    ->ArgNames({"w", "h"})
    ->Args({320, 240})
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond);

// search: 0 = depth-guided (the default), 1 = multi-scale with the depth size check,
// 2 = multi-scale blind (every window of the pyramid scored).
void BM_ScalingSearch(benchmark::State& state) {
  const WalkFrames& w = WalkFrames::get();
  HogDepthDetectorParams p;
  if (state.range(0) > 0) p.search = SearchMode::multiscale;
  p.multiscale_check_size = state.range(0) < 2;
  run_pipeline(state, w.camera, depth_of(w.frames), p);
}
BENCHMARK(BM_ScalingSearch)->ArgName("search")->Arg(0)->Arg(1)->Arg(2)->Unit(
    benchmark::kMillisecond);

}  // namespace
