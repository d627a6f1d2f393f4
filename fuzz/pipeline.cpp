// The whole pipeline (shipped models) fed arbitrary 16-bit frames. The input is a small tile of
// depth values -- byte 0 picks its width (1..80), the rest are little-endian uint16 -- scaled up
// (nearest neighbour) to a 640x480 CV_16UC1 frame, so that short inputs still make blobs the size
// of people. Each frame goes through a fresh sequence three times (tracks need hits to show up).
// Every output must be finite and in range.
#include "orient/pipeline.hpp"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "fuzz_support.hpp"

namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool angle(double a) { return std::isfinite(a) && a > -180.0 && a <= 180.0; }

void check(const orient::PipelineStep& step) {
  for (const orient::Detection& d : step.detections)
    if (!std::isfinite(d.score) || !std::isfinite(d.box.x) || !std::isfinite(d.box.y) ||
        !(d.box.w >= 0.0) || !(d.box.h >= 0.0))
      std::abort();
  for (const orient::PersonEstimate& p : step.result.persons) {
    const orient::Box& b = p.bbox;
    if (!std::isfinite(b.x) || !std::isfinite(b.y) || !(b.w >= 0.0 && std::isfinite(b.w)) ||
        !(b.h >= 0.0 && std::isfinite(b.h)) || !finite(p.position_m))
      std::abort();
    if ((p.orientation_deg && !angle(*p.orientation_deg)) ||
        (p.measured_orientation_deg && !angle(*p.measured_orientation_deg)) ||
        (p.walking_direction_deg && !angle(*p.walking_direction_deg)) ||
        (p.orientation_std_deg &&
         !(*p.orientation_std_deg >= 0.0 && std::isfinite(*p.orientation_std_deg))) ||
        (p.speed_mps && !(*p.speed_mps >= 0.0 && std::isfinite(*p.speed_mps))))
      std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const orient::Camera camera;  // 640x480, f = 525 px, 1.2 m, level
  static const std::unique_ptr<orient::Pipeline> pipeline = [] {
    // ORIENT_FUZZ_MODELS: another folder with detector.model and orientation.model.
    const char* dir = std::getenv("ORIENT_FUZZ_MODELS");
    const std::string models = std::string(dir ? dir : ORIENT_SOURCE_DIR "/models") + "/";
    return orient::Pipeline::create({}, camera,
                                    orient::DetectorModel::load(models + "detector.model"),
                                    orient::load_orientation_model(models + "orientation.model"));
  }();
  if (size < 3) return 0;
  const int w = 1 + data[0] % 80;
  const std::size_t values = (size - 1) / 2;
  const int h = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(60, values / w)));
  cv::Mat tile(h, w, CV_16UC1, cv::Scalar(0));
  for (std::size_t i = 0; i < values && i < static_cast<std::size_t>(w * h); ++i)
    tile.at<std::uint16_t>(static_cast<int>(i / w), static_cast<int>(i % w)) =
        static_cast<std::uint16_t>(data[1 + 2 * i] | (data[2 + 2 * i] << 8));

  orient::DepthFrame frame;
  cv::resize(tile, frame.depth, cv::Size(camera.pinhole.width, camera.pinhole.height), 0, 0,
             cv::INTER_NEAREST);
  frame.depth_scale = camera.depth_scale;
  pipeline->reset();
  for (int i = 0; i < 3; ++i) {
    frame.number = i;
    frame.timestamp_s = i / camera.fps;
    orient::fuzz::expect_only_bad_input([&] { check(pipeline->process(frame)); });
  }
  return 0;
}
