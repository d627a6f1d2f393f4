// orient-cli detect and run: the pipeline over a folder as run output JSONL (detect without the
// orientation stages), and what the pipeline commands share: model paths, options, overlays.

#include <CLI/CLI.hpp>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <thread>
#include <utility>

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

// A source's frames, read (PNG decoding) ahead on a thread of their own when asked, handed out
// in reading order through a small bounded queue, so that decoding overlaps the pipeline's work
// on the caller's thread. A read error reaches the caller at the frame where it happened, after
// the frames before it, as with a plain read().
class FrameReader {
 public:
  /// Frames held decoded ahead at most: enough to ride out one slow frame, little memory.
  static constexpr std::size_t kQueueFrames = 4;

  /// `read_ahead`: decode on a thread; otherwise read() reads the source directly. The source
  /// must not be used by anybody else until the reader is gone.
  FrameReader(DepthSource& source, bool read_ahead) : source_(source) {
    if (read_ahead) worker_ = std::thread([this] { decode_ahead(); });
  }
  ~FrameReader() {
    if (!worker_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    worker_.join();
  }
  FrameReader(const FrameReader&) = delete;
  FrameReader& operator=(const FrameReader&) = delete;

  /// As DepthSource::read.
  bool read(DepthFrame& out) {
    if (!worker_.joinable()) return source_.read(out);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
      return false;
    }
    out = std::move(queue_.front());
    queue_.pop_front();
    changed_.notify_all();
    return true;
  }

 private:
  void decode_ahead() {
    std::exception_ptr error;
    try {
      for (DepthFrame frame; source_.read(frame); frame = DepthFrame{}) {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return queue_.size() < kQueueFrames || stop_; });
        if (stop_) return;
        queue_.push_back(std::move(frame));
        changed_.notify_all();
      }
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = error;
    done_ = true;
    changed_.notify_all();
  }

  DepthSource& source_;
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable changed_;  ///< a frame was queued or taken, or the worker ended
  std::deque<DepthFrame> queue_;
  std::exception_ptr error_;  ///< the read error that ended the worker
  bool done_ = false;         ///< the worker has ended (end of the source or error_)
  bool stop_ = false;         ///< the reader is being destroyed
};

}  // namespace

std::string default_model_path(const std::string& file) {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("ORIENT_MODEL_DIR"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  dirs.emplace_back(ORIENT_INSTALL_MODEL_DIR);
  dirs.emplace_back(ORIENT_SOURCE_MODEL_DIR);
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::is_regular_file(d / file, ec)) return (d / file).string();
  }
  return (fs::path(ORIENT_SOURCE_MODEL_DIR) / file).string();
}

void add_pipeline_options(CLI::App& cmd, PipelineOptions& o, bool orientation) {
  cmd.add_option("--model", o.model,
                 "Detector model (default: detector.model in $ORIENT_MODEL_DIR, the installed "
                 "share/orient/models or the source tree's models/)");
  cmd.add_option("--search", o.search, "Where the detector looks")
      ->check(CLI::IsMember({"depth", "multiscale"}))
      ->capture_default_str();
  cmd.add_option("--min-hits", o.min_hits, "Detections before a track is reported")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd.add_option("--overlay", o.overlay_dir, "Write a PNG per frame with the persons to this folder");
  cmd.add_flag("!--ignore-poses", o.use_poses,
               "Filter people in the camera's ground frame even when frames carry camera poses");
  if (!orientation) return;
  cmd.add_option("--orientation-model", o.orientation_model,
                 "Orientation model (default: orientation.model, found like the detector's)");
  cmd.add_flag("!--no-face", o.face_cue, "Do not use the face cue on colour frames");
}

std::unique_ptr<Pipeline> make_pipeline(PipelineOptions& o, const Camera& camera,
                                        bool orientation) {
  if (o.model.empty()) o.model = default_model_path("detector.model");
  PipelineParams p;
  p.detector.search = o.search == "multiscale" ? SearchMode::multiscale : SearchMode::depth_guided;
  p.tracker.min_hits = o.min_hits;
  p.use_poses = o.use_poses;
  p.use_face_cue = orientation && o.face_cue;
  std::shared_ptr<const OrientationRegressor> regressor;
  if (orientation) {
    if (o.orientation_model.empty()) o.orientation_model = default_model_path("orientation.model");
    regressor = load_orientation_model(o.orientation_model);
  }
  return Pipeline::create(p, camera, DetectorModel::load(o.model), std::move(regressor));
}

cv::Mat overlay_image(const DepthFrame& frame, const FrameResult& result,
                      const std::vector<Box>& truth_boxes) {
  cv::Mat image = colourize_depth(frame.depth, frame.depth_scale);
  for (const Box& b : truth_boxes) draw_person(image, b, "", std::nullopt, {255, 255, 255});
  for (const PersonEstimate& p : result.persons)
    draw_person(image, p.bbox, (p.target ? "* " : "") + std::to_string(p.track_id),
                p.orientation_deg, p.target ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 255, 255),
                p.walking_direction_deg);
  return image;
}

void write_overlay(const std::string& overlay_dir, const DepthFrame& frame,
                   const FrameResult& result, const std::vector<Box>& truth_boxes) {
  fs::create_directories(overlay_dir);
  const std::string path = (fs::path(overlay_dir) / frame_file_name(frame.number)).string();
  if (!cv::imwrite(path, overlay_image(frame, result, truth_boxes)))
    throw BadInput(path, "cannot write the PNG");
}

namespace {

// detect and run are one loop: the pipeline with or without its orientation stages, JSONL
// written as each frame is done, overlays as PNGs or a video.
void register_pipeline_run(CLI::App& app, const GlobalOptions& g, const std::string& name,
                           const std::string& help, bool orientation) {
  struct Options {
    std::string dir;
    std::string out = "-";
    std::string video;
    int threads = 1;
    PipelineOptions pipeline;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(name, help);
  cmd->add_option("DIR", o->dir, "Dataset folder (orient or TUM RGB-D)")->required();
  cmd->add_option("--out", o->out, "JSON Lines file to write ('-' = stdout)")
      ->capture_default_str();
  cmd->add_option("--video", o->video, "Also write the overlays as a video (MJPG .avi)");
  cmd->add_option("--threads", o->threads,
                  "Threads: with 2 or more, one decodes frames ahead while the pipeline runs on "
                  "another (the output does not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  add_pipeline_options(*cmd, o->pipeline, orientation);
  cmd->callback([o, &g, name, orientation] {
    // Colour frames only feed the face cue.
    auto source = open_depth_source(o->dir, orientation && o->pipeline.face_cue);
    const Camera& camera = source->camera();
    const auto pipeline = make_pipeline(o->pipeline, camera, orientation);
    ResultWriter writer(o->out);
    std::optional<cv::VideoWriter> video;
    if (!o->video.empty()) {
      video.emplace(o->video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                    camera.fps > 0.0 ? camera.fps : 30.0,
                    cv::Size(camera.pinhole.width, camera.pinhole.height));
      if (!video->isOpened()) throw BadInput(o->video, "cannot open a video for writing");
    }
    Progress progress(name, source->size(), g);
    FrameReader reader(*source, o->threads >= 2);
    DepthFrame frame;
    while (reader.read(frame)) {
      const PipelineStep step = pipeline->process(frame);
      writer.write(step.result);
      if (!o->pipeline.overlay_dir.empty())
        write_overlay(o->pipeline.overlay_dir, frame, step.result);
      if (video) video->write(overlay_image(frame, step.result));
      progress.tick();
    }
    progress.finish();
  });
}

}  // namespace

void register_detect(CLI::App& app, const GlobalOptions& g) {
  register_pipeline_run(app, g, "detect",
                        "Find, track and place people in a dataset folder (run output JSON Lines, "
                        "orientation fields null)",
                        false);
}

void register_run(CLI::App& app, const GlobalOptions& g) {
  register_pipeline_run(
      app, g, "run",
      "Every person's position and orientation in a dataset folder (run output JSON Lines)", true);
}

}  // namespace orient::cli
