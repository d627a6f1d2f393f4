// The virtual camera's cost per crop on a 640x480 frame, one core: the geometry
// (make_virtual_camera), the depth crop (hole-aware bilinear, re-expressed along the virtual axis)
// and the colour crop (cv::remap, bilinear), for crop sizes of 56 (the orientation regressor's
// window height), 96 (the default) and 224 (the 002 document's network input).
// Run: build/bench/orient_bench --benchmark_filter=VirtualCamera

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "../tests/support/synthetic_depth.hpp"
#include "orient/virtual_camera.hpp"

namespace {

using namespace orient;

// One person 1.2 m to the right at 2.5 m (off-axis), with a colour frame.
struct Fixture {
  Camera camera = synth::camera(640, 480);
  synth::Rendered scene = [this] {
    synth::Scene s;
    synth::add_floor(s);
    synth::add_wall(s, 5.0);
    synth::add_person(s, 1.2, 2.5, 30.0);
    synth::Rendered r = synth::render(s, camera);
    r.frame.colour = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
    return r;
  }();

  static const Fixture& get() {
    cv::setNumThreads(1);
    static const Fixture f;
    return f;
  }
  VirtualCameraParams params(int crop_px) const {
    VirtualCameraParams p;
    p.crop_px = crop_px;
    return p;
  }
};

void BM_VirtualCameraGeometry(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const VirtualCameraParams p = f.params(96);
  for (auto _ : state) {
    const VirtualCamera vc = make_virtual_camera(f.camera, f.scene.persons.at(0), p);
    benchmark::DoNotOptimize(vc.camera_from_virtual.data());
  }
}
BENCHMARK(BM_VirtualCameraGeometry);

void BM_VirtualCameraDepthCrop(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const VirtualCameraParams p = f.params(static_cast<int>(state.range(0)));
  const VirtualCamera vc = make_virtual_camera(f.camera, f.scene.persons.at(0), p);
  for (auto _ : state) {
    const cv::Mat z = virtual_crop_depth(f.scene.frame, vc, p);
    benchmark::DoNotOptimize(z.data);
  }
}
BENCHMARK(BM_VirtualCameraDepthCrop)->Arg(56)->Arg(96)->Arg(224)->Unit(benchmark::kMicrosecond);

// The same from a float frame (metres): DepthFrame::validate checks the whole frame's range.
void BM_VirtualCameraDepthCropFloat(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const VirtualCameraParams p = f.params(96);
  const VirtualCamera vc = make_virtual_camera(f.camera, f.scene.persons.at(0), p);
  DepthFrame metres;
  metres.depth = f.scene.frame.metres();
  for (auto _ : state) {
    const cv::Mat z = virtual_crop_depth(metres, vc, p);
    benchmark::DoNotOptimize(z.data);
  }
}
BENCHMARK(BM_VirtualCameraDepthCropFloat)->Unit(benchmark::kMicrosecond);

void BM_VirtualCameraColourCrop(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const VirtualCameraParams p = f.params(static_cast<int>(state.range(0)));
  const VirtualCamera vc = make_virtual_camera(f.camera, f.scene.persons.at(0), p);
  for (auto _ : state) {
    const cv::Mat c = virtual_crop_image(f.scene.frame.colour, vc);
    benchmark::DoNotOptimize(c.data);
  }
}
BENCHMARK(BM_VirtualCameraColourCrop)->Arg(56)->Arg(96)->Arg(224)->Unit(benchmark::kMicrosecond);

}  // namespace
