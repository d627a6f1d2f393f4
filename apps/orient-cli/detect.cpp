// orient-cli detect: the detector, box tracker and positions over a folder, as run output JSONL.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "detect_run.hpp"
#include "orient/dataset.hpp"
#include "orient/depth_source.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"

#ifndef ORIENT_SOURCE_MODEL_DIR
#error "ORIENT_SOURCE_MODEL_DIR (the source tree's models/) must be defined by the build"
#endif
#ifndef ORIENT_INSTALL_MODEL_DIR
#error "ORIENT_INSTALL_MODEL_DIR (the installed models/) must be defined by the build"
#endif

namespace orient::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kModelFile = "detector.model";

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string default_detector_model_path() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("ORIENT_MODEL_DIR"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  dirs.emplace_back(ORIENT_INSTALL_MODEL_DIR);
  dirs.emplace_back(ORIENT_SOURCE_MODEL_DIR);
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::is_regular_file(d / kModelFile, ec)) return (d / kModelFile).string();
  }
  return (fs::path(ORIENT_SOURCE_MODEL_DIR) / kModelFile).string();
}

void add_detect_options(CLI::App& cmd, DetectOptions& o) {
  cmd.add_option("--model", o.model,
                 "Detector model (default: detector.model in $ORIENT_MODEL_DIR, the installed "
                 "share/orient/models or the source tree's models/)");
  cmd.add_option("--search", o.search, "Where the detector looks")
      ->check(CLI::IsMember({"depth", "multiscale"}))
      ->capture_default_str();
  cmd.add_option("--min-hits", o.min_hits, "Detections before a track is reported")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd.add_option("--overlay", o.overlay_dir, "Write a PNG per frame with the boxes to this folder");
}

DetectPipeline::DetectPipeline(const DetectOptions& options, const Camera& camera)
    : model_path_(options.model.empty() ? default_detector_model_path() : options.model),
      camera_(camera) {
  DetectorModel model = DetectorModel::load(model_path_);
  HogDepthDetectorParams dp;
  dp.layout = model.layout();
  dp.search = options.search == "multiscale" ? SearchMode::multiscale : SearchMode::depth_guided;
  detector_ = HogDepthDetector::create(dp, std::move(model));
  BoxTrackerParams tp;
  tp.min_hits = options.min_hits;
  tracker_ = BoxTracker::create(tp, camera_);
}

DetectStep DetectPipeline::process(const DepthFrame& frame) {
  DetectStep step;
  auto t0 = std::chrono::steady_clock::now();
  step.detections = detector_->detect(frame, camera_);
  step.detect_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  step.tracks = tracker_->update(step.detections, frame.timestamp_s, &frame);
  step.track_ms = ms_since(t0);
  step.result.frame = frame.number;
  step.result.timestamp_s = frame.timestamp_s;
  for (const Track& t : step.tracks) {
    if (!t.confirmed) continue;
    PersonEstimate& p = step.result.persons.emplace_back();
    p.track_id = t.id;
    p.target = t.target;
    p.bbox = t.box;
    p.position_m = t.position_m;
    const Eigen::Vector2d v(t.velocity_mps.x(), t.velocity_mps.y());
    p.speed_mps = v.norm();
  }
  return step;
}

void write_overlay(const std::string& overlay_dir, const DepthFrame& frame,
                   const FrameResult& result, const std::vector<Box>& truth_boxes) {
  fs::create_directories(overlay_dir);
  cv::Mat image = colourize_depth(frame.depth, frame.depth_scale);
  for (const Box& b : truth_boxes) draw_person(image, b, "", std::nullopt, {255, 255, 255});
  for (const PersonEstimate& p : result.persons)
    draw_person(image, p.bbox, (p.target ? "* " : "") + std::to_string(p.track_id), std::nullopt,
                p.target ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 255, 255));
  const std::string path = (fs::path(overlay_dir) / frame_file_name(frame.number)).string();
  if (!cv::imwrite(path, image)) throw BadInput(path, "cannot write the PNG");
}

void register_detect(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string dir;
    std::string out = "-";
    DetectOptions detect;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "detect", "Find, track and place people in a dataset folder (run output JSON Lines)");
  cmd->add_option("DIR", o->dir, "Dataset folder (orient or TUM RGB-D)")->required();
  cmd->add_option("--out", o->out, "JSON Lines file to write ('-' = stdout)")
      ->capture_default_str();
  add_detect_options(*cmd, o->detect);
  cmd->callback([o, &g] {
    auto source = open_depth_source(o->dir);
    DetectPipeline pipeline(o->detect, source->camera());
    ResultWriter writer(o->out);
    Progress progress("detect", source->size(), g);
    DepthFrame frame;
    while (source->read(frame)) {
      const DetectStep step = pipeline.process(frame);
      writer.write(step.result);
      if (!o->detect.overlay_dir.empty()) write_overlay(o->detect.overlay_dir, frame, step.result);
      progress.tick();
    }
    progress.finish();
  });
}

}  // namespace orient::cli
