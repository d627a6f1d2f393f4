// Detector and box tracker on a 640x480 synthetic frame with one person, on one core:
// depth-guided search vs the multi-scale pyramid (size-checked and fully blind), the tracker's
// update, and OpenCV's HOGDescriptor default people detector on the same frame as the peer.
// The target: detector + tracker under 2 ms per frame and at least 20x faster than the peer.
// Run: build/bench/orient_bench --benchmark_filter='Detect|Tracker|OpenCv'

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>
#include <string>
#include <utility>
#include <vector>

#include "../tests/support/trained_detector.hpp"
#include "orient/detector.hpp"
#include "orient/pipeline.hpp"
#include "orient/sim/scenario.hpp"
#include "orient/tracker.hpp"
#include "pipeline_loop.hpp"

namespace {

using namespace orient;

// The scene and the model are built once: a model trained on the synthetic scenes of the tests
// (the detector's cost does not depend on what the weights are), one person at 2.5 m.
struct Fixture {
  Camera camera = synth::camera(640, 480);
  DetectorModel model = synth::train_small_detector().model;
  synth::Rendered scene = [this] {
    synth::Scene s;
    synth::add_floor(s);
    synth::add_wall(s, 5.0);
    synth::add_person(s, 0.3, 2.5, 30.0);
    return synth::render(s, camera);
  }();

  // Called before each benchmark's timed loop: training is not timed, and OpenCV runs on one
  // thread, for orient and for the peer alike.
  static const Fixture& get() {
    cv::setNumThreads(1);
    static const Fixture f;
    return f;
  }
};

void run_detector(benchmark::State& state, const HogDepthDetectorParams& params) {
  const Fixture& f = Fixture::get();
  const auto detector = HogDepthDetector::create(params, f.model);
  std::size_t found = 0;
  for (auto _ : state) {
    const std::vector<Detection> d = detector->detect(f.scene.frame, f.camera);
    found = d.size();
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["found"] = static_cast<double>(found);
  state.counters["windows"] =
      static_cast<double>(detector->score_windows(f.scene.frame, f.camera).size());
}

void BM_DetectDepthGuided(benchmark::State& state) { run_detector(state, {}); }

void BM_DetectMultiscale(benchmark::State& state) {
  HogDepthDetectorParams p;
  p.search = SearchMode::multiscale;
  run_detector(state, p);
}

void BM_DetectMultiscaleBlind(benchmark::State& state) {
  HogDepthDetectorParams p;
  p.search = SearchMode::multiscale;
  p.multiscale_check_size = false;
  run_detector(state, p);
}

// The tracker's update with state.range(0) people walking across the view.
void BM_TrackerUpdate(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const auto tracker = BoxTracker::create({}, f.camera);
  const int people = static_cast<int>(state.range(0));
  double t = 0.0;
  for (auto _ : state) {
    std::vector<Detection> dets;
    for (int k = 0; k < people; ++k) {
      const double x = 40.0 + 100.0 * k + 30.0 * std::sin(t);
      const Box box{x, 120.0, 70.0, 180.0};
      dets.push_back({box, 1.0, 2.5, box});
    }
    t += 1.0 / 30.0;
    benchmark::DoNotOptimize(tracker->update(dets, t).data());
  }
}

void BM_DetectAndTrack(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const auto detector = HogDepthDetector::create({}, f.model);
  const auto tracker = BoxTracker::create({}, f.camera);
  double t = 0.0;
  for (auto _ : state) {
    t += 1.0 / 30.0;
    benchmark::DoNotOptimize(tracker->update(detector->detect(f.scene.frame, f.camera), t).data());
  }
}

// The shipped models on frames 60-89 of a scenario (Kinect v1 noise, rooms with clutter; the
// walker is in view by then), cycled: what a robot's frames cost, not a clean synthetic one.
// multi-person seed 10 shows 2.9 people per frame there, seed 7 3.5 (seed 5's clip, used before
// people kept apart in the simulator, now shows one).
struct ScenarioFrames {
  Camera camera;
  std::vector<DepthFrame> frames;
  static const ScenarioFrames& get(const std::string& name, std::uint64_t seed) {
    cv::setNumThreads(1);
    static std::map<std::pair<std::string, std::uint64_t>, ScenarioFrames> cache;
    auto it = cache.find({name, seed});
    if (it != cache.end()) return it->second;
    sim::ScenarioParams p;
    p.name = name;
    p.seed = seed;
    p.frames = 90;
    const auto scenario = sim::Scenario::create(p);
    ScenarioFrames f{scenario->camera(), {}};
    for (int i = 60; i < p.frames; ++i) f.frames.push_back(scenario->render(i).frame);
    return cache.emplace(std::pair{name, seed}, std::move(f)).first->second;
  }
};

// Detector + tracker, or (orientation) the whole pipeline with the shipped regressor and the
// orientation trackers (no face cue: these frames have no colour).
void pipeline_on_scenario(benchmark::State& state, const std::string& name, std::uint64_t seed,
                          bool orientation) {
  const ScenarioFrames& s = ScenarioFrames::get(name, seed);
  PipelineParams params;
  params.use_face_cue = false;
  bench::run_pipeline(
      state, s.camera, s.frames, params,
      orientation ? load_orientation_model(bench::kModels + "orientation.model") : nullptr);
}
BENCHMARK_CAPTURE(pipeline_on_scenario, detect_track_walk_square, std::string("walk-square"), 5,
                  false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(pipeline_on_scenario, detect_track_multi_person, std::string("multi-person"), 10,
                  false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(pipeline_on_scenario, detect_track_crowd, std::string("multi-person"), 7, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(pipeline_on_scenario, detect_track_negatives, std::string("negatives"), 5, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(pipeline_on_scenario, whole_pipeline_walk_square, std::string("walk-square"), 5,
                  true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(pipeline_on_scenario, whole_pipeline_multi_person, std::string("multi-person"),
                  10, true)
    ->Unit(benchmark::kMillisecond);

// The peer: OpenCV's HOG people detector (64x128 window, 1.05 pyramid) on the same frame's
// depth as 8-bit grey (0-6 m over 0-255).
void BM_OpenCvDefaultPeopleDetector(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  cv::Mat gray8;
  f.scene.frame.depth.convertTo(gray8, CV_8U, 255.0 / 6000.0);
  cv::HOGDescriptor hog;
  hog.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  std::vector<cv::Rect> found;
  for (auto _ : state) {
    hog.detectMultiScale(gray8, found);
    benchmark::DoNotOptimize(found.data());
  }
}

BENCHMARK(BM_DetectDepthGuided)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectMultiscale)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_DetectMultiscaleBlind)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TrackerUpdate)->Arg(1)->Arg(5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectAndTrack)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvDefaultPeopleDetector)->Unit(benchmark::kMillisecond);

}  // namespace
