// orient-cli detect and run: the pipeline over a folder as run output JSONL (detect without the
// orientation stages), and what the pipeline commands share: model paths, options, overlays.

#include <signal.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "cli_common.hpp"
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

// A folder's frames in reading order, decoded (PNG decoding) ahead by `decoders` threads when
// asked, so that decoding overlaps the pipeline's work on the caller's thread. Each decoder has
// its own DepthSource over the folder (a source is not thread-safe) and decodes every
// decoders-th frame into a window of slots just ahead of the caller; read() hands the frames out
// in order. An unreadable frame's error reaches the caller at that frame and reading goes on
// after it, exactly as with DepthSource::read, so the output cannot depend on the thread count.
class FrameReader {
 public:
  /// Frames each decoder may hold decoded ahead: enough to ride out one slow frame, little
  /// memory (a 640x480 depth frame is 0.6 MB).
  static constexpr std::size_t kAheadPerDecoder = 4;

  /// `decoders` = 0: read() reads one source directly, on the caller's thread.
  FrameReader(const std::string& dir, bool colour, int decoders) {
    sources_.push_back(open_depth_source(dir, colour));
    for (int k = 1; k < decoders; ++k) {
      sources_.push_back(open_depth_source(dir, colour));
      if (sources_.back()->info().frame_numbers != sources_.front()->info().frame_numbers)
        throw BadInput(dir, "its frames changed while it was being opened");
    }
    if (decoders == 0) return;
    slots_.resize(kAheadPerDecoder * sources_.size());
    for (std::size_t k = 0; k < sources_.size(); ++k)
      workers_.emplace_back([this, k] { decode(k); });
  }
  ~FrameReader() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  FrameReader(const FrameReader&) = delete;
  FrameReader& operator=(const FrameReader&) = delete;

  /// The folder's camera and frame count (every decoder's source has the same).
  const DepthSource& source() const { return *sources_.front(); }

  /// As DepthSource::read: false at the end; throws the frame's error (BadInput for an
  /// unreadable frame) after moving past it.
  bool read(DepthFrame& out) {
    if (workers_.empty()) return sources_.front()->read(out);
    if (next_ == source().size()) return false;
    Slot& slot = slots_[next_ % slots_.size()];
    Slot taken;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return slot.ready; });
      taken = std::exchange(slot, Slot{});
      ++next_;
    }
    changed_.notify_all();
    if (taken.error) std::rethrow_exception(taken.error);
    out = std::move(taken.frame);
    return true;
  }

 private:
  struct Slot {
    bool ready = false;  ///< frame or error is set
    DepthFrame frame;
    std::exception_ptr error;
  };

  // Decoder k: frames k, k + decoders, ..., each once its slot is free (the caller is within
  // the window of it).
  void decode(std::size_t k) {
    DepthSource& source = *sources_[k];
    for (std::size_t i = k; i < source.size(); i += sources_.size()) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return i < next_ + slots_.size() || stop_; });
        if (stop_) return;
      }
      Slot slot;
      try {
        source.seek(i);
        source.read(slot.frame);
      } catch (...) {
        slot.error = std::current_exception();
      }
      slot.ready = true;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        slots_[i % slots_.size()] = std::move(slot);
      }
      changed_.notify_all();
    }
  }

  std::vector<std::unique_ptr<DepthSource>> sources_;  ///< one per decoder (at least one)
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable changed_;  ///< a slot was filled or taken, or stop_ was set
  std::vector<Slot> slots_;          ///< frame i is in slots_[i % size]
  std::size_t next_ = 0;             ///< the frame read() returns next
  bool stop_ = false;                ///< the reader is being destroyed
};

// SIGINT and SIGTERM while a run is going: set a flag that the frame loop checks after each
// frame, so that the run stops between frames with its output complete. The previous handlers
// come back when the run ends.
volatile std::sig_atomic_t g_interrupted = 0;

class InterruptFlag {
 public:
  InterruptFlag() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = [](int) { g_interrupted = 1; };
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptFlag() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;
  bool raised() const { return g_interrupted != 0; }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

/// The exit code of a run stopped by SIGINT or SIGTERM (128 + SIGINT, as shells report it).
constexpr int kExitInterrupted = 130;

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

// The options of detect and run.
struct RunOptions {
  std::string dir;
  std::string out = "-";
  std::string video;
  int threads = 1;
  PipelineOptions pipeline;
};

// detect and run are one loop: the pipeline with or without its orientation stages, JSONL
// written as each frame is done, overlays as PNGs or a video. An unreadable frame is skipped
// with a warning and the run goes on (BadInput at the end); an output that cannot be written
// ends it at once (BadInput). When SIGINT or SIGTERM stopped the run after a frame, returns
// the number of frames in the output.
std::optional<std::size_t> run_folder(RunOptions& o, const GlobalOptions& g,
                                      const std::string& name, bool orientation) {
  // Colour frames only feed the face cue.
  FrameReader reader(o.dir, orientation && o.pipeline.face_cue, o.threads >= 2 ? o.threads : 0);
  const Camera& camera = reader.source().camera();
  const auto pipeline = make_pipeline(o.pipeline, camera, orientation);
  ResultWriter writer(o.out);
  std::optional<cv::VideoWriter> video;
  if (!o.video.empty()) {
    video.emplace(o.video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                  camera.fps > 0.0 ? camera.fps : 30.0,
                  cv::Size(camera.pinhole.width, camera.pinhole.height));
    if (!video->isOpened()) throw BadInput(o.video, "cannot open a video for writing");
  }
  const std::size_t total = reader.source().size();
  Progress progress(name, total, g);
  const InterruptFlag interrupt;
  std::size_t skipped = 0;
  DepthFrame frame;
  while (!interrupt.raised()) {
    try {
      if (!reader.read(frame)) break;
    } catch (const BadInput& e) {
      std::cerr << "orient-cli: warning: " << one_line(e.what()) << "; frame skipped"
                << std::endl;
      ++skipped;
      progress.tick();
      continue;
    }
    const PipelineStep step = pipeline->process(frame);
    writer.write(step.result);
    if (!o.pipeline.overlay_dir.empty()) write_overlay(o.pipeline.overlay_dir, frame, step.result);
    if (video) video->write(overlay_image(frame, step.result));
    progress.tick();
  }
  if (interrupt.raised()) return writer.lines_written();
  progress.finish();
  if (skipped > 0)
    throw BadInput(o.dir, std::to_string(skipped) + " of " + std::to_string(total) +
                              " frames could not be read and were skipped");
  return std::nullopt;
}

void register_pipeline_run(CLI::App& app, const GlobalOptions& g, const std::string& name,
                           const std::string& help, bool orientation) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(name, help);
  cmd->add_option("DIR", o->dir, "Dataset folder (orient or TUM RGB-D)")->required();
  cmd->add_option("--out", o->out, "JSON Lines file to write ('-' = stdout)")
      ->capture_default_str();
  cmd->add_option("--video", o->video, "Also write the overlays as a video (MJPG .avi)");
  cmd->add_option("--threads", o->threads,
                  "Threads: with N >= 2, N threads decode frames ahead while the pipeline runs "
                  "(the output does not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  add_pipeline_options(*cmd, o->pipeline, orientation);
  cmd->callback([o, &g, name, orientation] {
    const std::optional<std::size_t> interrupted = run_folder(*o, g, name, orientation);
    if (!interrupted) return;
    // cli::run maps only exceptions to exit codes, and an interruption is not an error. Every
    // resource of the run is released by now; std::exit flushes the streams.
    std::cerr << "orient-cli: interrupted after " << *interrupted << " frames" << std::endl;
    std::exit(kExitInterrupted);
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
