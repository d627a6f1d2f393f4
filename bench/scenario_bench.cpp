// Rendering speed of whole simulated frames: people, room, sensor noise and 16-bit quantisation,
// as `orient-cli synth` makes them (one thread; synth renders frames on several).
#include <benchmark/benchmark.h>

#include "orient/sim/scenario.hpp"

namespace {

void render_frames(benchmark::State& state, const char* name, orient::sim::SensorKind sensor) {
  orient::sim::ScenarioParams p;
  p.name = name;
  p.sensor = sensor;
  p.frames = 200;
  const auto scenario = orient::sim::Scenario::create(p);
  scenario->render(0);  // builds and caches the room
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(scenario->render(i));
    i = (i + 1) % p.frames;
  }
  state.SetItemsProcessed(state.iterations());
}

using orient::sim::SensorKind;
BENCHMARK_CAPTURE(render_frames, walk_square_kinect1, "walk-square", SensorKind::kinect1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_frames, walk_square_tof, "walk-square", SensorKind::tof)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_frames, walk_square_stereo, "walk-square", SensorKind::stereo)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_frames, walk_square_ideal, "walk-square", SensorKind::ideal)
    ->Unit(benchmark::kMillisecond);
// train renders every frame's room again (no cached background): the synth worst case.
BENCHMARK_CAPTURE(render_frames, train_kinect1, "train", SensorKind::kinect1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_frames, moving_camera_kinect1, "moving-camera", SensorKind::kinect1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
