// Time of SensorModel::apply() per model on a 640x480 room (floor, back wall, a person-sized box
// and a dark sofa-sized box), on one core: the models are meant to take under 5 ms a frame.

#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "orient/sim/sensor.hpp"

namespace {

using orient::sim::RenderedFrame;
using orient::sim::SensorModel;
using orient::sim::SensorParams;

const orient::PinholeCamera kCam;

void fill(RenderedFrame& f, int u, int v, double z, float albedo, double cos) {
  f.depth_m.at<float>(v, u) = static_cast<float>(z);
  f.ir_albedo.at<float>(v, u) = albedo;
  f.cos_incidence.at<float>(v, u) = static_cast<float>(cos);
}

RenderedFrame room() {
  RenderedFrame f;
  f.depth_m.create(kCam.height, kCam.width, CV_32FC1);
  f.ir_albedo.create(kCam.height, kCam.width, CV_32FC1);
  f.cos_incidence.create(kCam.height, kCam.width, CV_32FC1);
  constexpr double kHeight = 1.0, kWall = 4.5;
  for (int v = 0; v < kCam.height; ++v) {
    const double y = (v - kCam.cy) / kCam.fy;
    for (int u = 0; u < kCam.width; ++u) {
      const double x = (u - kCam.cx) / kCam.fx, len = std::sqrt(1 + x * x + y * y);
      if (y > 0 && kHeight / y < kWall) {
        fill(f, u, v, kHeight / y, 0.4f, y / len);
      } else {
        fill(f, u, v, kWall, 0.6f, 1 / len);
      }
      if (u >= 280 && u < 360 && v >= 100 && v < 420) fill(f, u, v, 2.0, 0.5f, 0.9);
      if (u >= 420 && u < 600 && v >= 260 && v < 400) fill(f, u, v, 2.6, 0.08f, 0.8);
    }
  }
  return f;
}

void run(benchmark::State& state, const SensorParams& params) {
  cv::setNumThreads(1);  // one core, as the 5 ms target is stated
  const RenderedFrame frame = room();
  const auto model = SensorModel::create(params);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    cv::Mat z = model->apply(frame, kCam, ++seed);
    benchmark::DoNotOptimize(z.data);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Ideal(benchmark::State& s) { run(s, SensorParams::ideal()); }
void BM_Kinect1(benchmark::State& s) { run(s, SensorParams::kinect1()); }
void BM_Tof(benchmark::State& s) { run(s, SensorParams::tof()); }
void BM_Stereo(benchmark::State& s) { run(s, SensorParams::stereo()); }
BENCHMARK(BM_Ideal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kinect1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Tof)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stereo)->Unit(benchmark::kMillisecond);

}  // namespace
