// Time of the ray-casting renderer on its training workload: a 640x480 frame of a random room
// (build_scene) with one person (body_solids, about 35 solids) 2-4 m ahead of a level camera 1.2 m
// up, on one core. The target is well under 3 ms a frame for depth (with albedo, incidence and
// owner). Each iteration renders the next of 8 rooms, so the time is an average over rooms.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "orient/sim/body.hpp"
#include "orient/sim/render.hpp"
#include "orient/sim/scene.hpp"

namespace {

using namespace orient::sim;

struct World {
  Solids room, person, all;
};

const std::vector<World>& worlds() {
  static const std::vector<World> w = [] {
    std::vector<World> out;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const Scene scene = build_scene({}, seed);
      std::mt19937_64 rng(seed);
      BodyState state;
      state.yaw_deg = std::uniform_real_distribution<double>(-180.0, 180.0)(rng);
      for (const Eigen::Vector2d& p : scene.free_positions(0.25, 0.4))
        if (p.y() > 2.0 && p.y() < 4.0 && std::abs(p.x()) < 1.0) {
          state.floor_xy = p;
          break;
        }
      World world;
      world.room = scene.solids;
      world.person = body_solids(random_subject(rng), state, 1);
      world.all = world.room;
      world.all.insert(world.all.end(), world.person.begin(), world.person.end());
      out.push_back(std::move(world));
    }
    return out;
  }();
  return w;
}

const orient::PinholeCamera kCam;  // 640x480, f = 525 px

Eigen::Isometry3d pose() {
  orient::GroundFrame ground;
  ground.height_m = 1.2;
  return ground.ground_from_camera();
}

double mean_solids() {
  double n = 0;
  for (const World& w : worlds()) n += static_cast<double>(w.all.size());
  return n / static_cast<double>(worlds().size());
}

// A new RenderedFrame every frame (value in, value out).
void BM_Render(benchmark::State& state) {
  RenderParams params;
  params.colour = state.range(0) != 0;
  const auto renderer = Renderer::create(params);
  const Eigen::Isometry3d p = pose();
  std::size_t i = 0;
  for (auto _ : state) {
    RenderedFrame f = renderer->render(worlds()[i++ % worlds().size()].all, kCam, p);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
  state.counters["solids"] = mean_solids();
}
BENCHMARK(BM_Render)->ArgName("colour")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Reusing the caller's buffers (render_into): the steady state of a rendering loop.
void BM_RenderInto(benchmark::State& state) {
  RenderParams params;
  params.colour = state.range(0) != 0;
  const auto renderer = Renderer::create(params);
  const Eigen::Isometry3d p = pose();
  RenderedFrame f;
  std::size_t i = 0;
  for (auto _ : state) {
    renderer->render_into(worlds()[i++ % worlds().size()].all, kCam, p, f);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
  state.counters["solids"] = mean_solids();
}
BENCHMARK(BM_RenderInto)->ArgName("colour")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A person moving in front of a static room rendered once: only the person's pixels are cast.
void BM_RenderOver(benchmark::State& state) {
  RenderParams params;
  params.colour = state.range(0) != 0;
  const auto renderer = Renderer::create(params);
  const Eigen::Isometry3d p = pose();
  std::vector<RenderedFrame> backgrounds;
  for (const World& w : worlds()) backgrounds.push_back(renderer->render(w.room, kCam, p));
  RenderedFrame f;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % worlds().size();
    renderer->render_over_into(backgrounds[k], worlds()[k].person, kCam, p, f);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
}
BENCHMARK(BM_RenderOver)->ArgName("colour")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_BuildScene(benchmark::State& state) {
  std::uint64_t seed = 0;
  for (auto _ : state) {
    Scene s = build_scene({}, ++seed);
    benchmark::DoNotOptimize(s.solids.data());
  }
}
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMicrosecond);

}  // namespace
