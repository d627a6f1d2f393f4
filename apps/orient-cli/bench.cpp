// orient-cli bench: the whole pipeline's speed and memory over a folder, stage by stage. The
// frames are decoded once up front (that time is its own stage), then the pipeline runs over
// them from decoded frame to JSONL record (formatted, not written), as often as --repeat says.
// Every record is checked (formatting refuses NaN and out-of-range values, and the track ids),
// so that a long run (scripts/soak.sh) is also a check of the outputs.

#include <fmt/format.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "detect_run.hpp"
#include "orient/depth_source.hpp"
#include "orient/error.hpp"

namespace orient::cli {
namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// CPU time of the calling thread, ms: unlike the wall clock, not stretched when other processes
// share the core.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Peak resident set size so far (getrusage; Linux reports kilobytes), MB.
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Resident set size now (/proc/self/statm, in pages), MB; 0 where there is no /proc.
double current_rss_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0.0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

// The q-quantile (0..1) of `v`, nearest rank; 0 for no samples.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// What format_result_line does not check and a long run must keep: track ids positive and
// unique within the frame. Throws std::logic_error (an internal error: exit 1) otherwise.
void check_track_ids(const FrameResult& r) {
  std::vector<int> ids;
  for (const PersonEstimate& p : r.persons) ids.push_back(p.track_id);
  std::sort(ids.begin(), ids.end());
  if ((!ids.empty() && ids.front() <= 0) || std::adjacent_find(ids.begin(), ids.end()) != ids.end())
    throw std::logic_error(fmt::format("frame {}: track ids not positive and unique", r.frame));
}

// The stages timed per frame: the pipeline's own timings, the JSONL record, the whole (wall
// clock), and the whole in CPU time.
enum Stage { kDetect, kTrack, kOrientation, kRecord, kPipeline, kPipelineCpu, kStages };
constexpr std::array<const char*, kStages> kStageNames = {
    "detect", "track", "orientation", "record", "pipeline", "pipeline_cpu"};

}  // namespace

void register_bench(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string dir;
    bool json = false;
    int repeat = 1;
    PipelineOptions pipeline;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time the whole pipeline per stage over a dataset folder (median, p99, fps, memory)");
  cmd->add_option("DIR", o->dir, "Dataset folder (orient or TUM RGB-D)")->required();
  cmd->add_flag("--json", o->json, "Print the figures as one JSON object");
  cmd->add_option("--repeat", o->repeat,
                  "Run over the folder this many times (timestamps continue, so tracks end and "
                  "begin as in one long recording)")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  add_pipeline_options(*cmd, o->pipeline, true);
  cmd->callback([o, &g] {
    if (!o->pipeline.overlay_dir.empty())
      throw InvalidParams("bench: --overlay is not supported (bench times the pipeline only)");
    auto source = open_depth_source(o->dir, o->pipeline.face_cue);
    const Camera camera = source->camera();
    const auto pipeline = make_pipeline(o->pipeline, camera, true);

    std::vector<DepthFrame> frames(source->size());
    std::vector<double> decode_ms;
    {
      Progress progress("bench decode", frames.size(), g);
      for (DepthFrame& f : frames) {
        const auto t0 = Clock::now();
        source->read(f);
        decode_ms.push_back(ms_between(t0, Clock::now()));
        progress.tick();
      }
      progress.finish();
    }
    if (frames.empty()) throw BadInput(o->dir, "has no frames");
    // Each pass over the folder continues the clock: one frame interval after the last frame.
    const double interval_s =
        frames.size() > 1 ? (frames.back().timestamp_s - frames.front().timestamp_s) /
                                static_cast<double>(frames.size() - 1)
                          : 1.0 / (camera.fps > 0.0 ? camera.fps : 30.0);
    const double pass_s = frames.back().timestamp_s - frames.front().timestamp_s + interval_s;

    const std::size_t total = frames.size() * static_cast<std::size_t>(o->repeat);
    // Every sample's memory is taken (and touched) before the run, so that the memory figures
    // show the pipeline's growth, not the samples'.
    std::array<std::vector<double>, kStages> samples;
    for (auto& s : samples) s.assign(total, 0.0);
    const std::size_t early_frames = std::min<std::size_t>(1000, total);
    double early_rss = 0.0, early_peak = 0.0;
    const double decoded_rss = current_rss_mb();
    std::size_t persons = 0, n = 0;
    const double cpu_start = thread_cpu_ms();
    Progress progress("bench", total, g);
    const auto start = Clock::now();
    for (int pass = 0; pass < o->repeat; ++pass) {
      for (const DepthFrame& decoded : frames) {
        DepthFrame f = decoded;  // shares the pixels
        f.timestamp_s += pass * pass_s;
        const double cpu0 = thread_cpu_ms();
        const auto t0 = Clock::now();
        const PipelineStep step = pipeline->process(f);
        const auto t1 = Clock::now();
        const std::string line = format_result_line(step.result);
        const auto t2 = Clock::now();
        const double cpu2 = thread_cpu_ms();
        check_track_ids(step.result);
        persons += step.result.persons.size();
        samples[kDetect][n] = step.timings.detector_ms;
        samples[kTrack][n] = step.timings.tracker_ms;
        samples[kOrientation][n] = step.timings.orientation_ms;
        samples[kRecord][n] = ms_between(t1, t2);
        samples[kPipeline][n] = ms_between(t0, t2);
        samples[kPipelineCpu][n] = cpu2 - cpu0;
        if (++n == early_frames) {
          early_rss = current_rss_mb();
          early_peak = peak_rss_mb();
        }
        progress.tick();
      }
    }
    const double wall_s = ms_between(start, Clock::now()) / 1000.0;
    const double cpu_s = (thread_cpu_ms() - cpu_start) / 1000.0;
    const double end_rss = current_rss_mb(), peak_rss = peak_rss_mb();
    progress.finish();

    nlohmann::json j;
    j["frames"] = total;
    j["folder_frames"] = frames.size();
    j["repeat"] = o->repeat;
    j["width"] = camera.pinhole.width;
    j["height"] = camera.pinhole.height;
    j["search"] = o->pipeline.search;
    j["colour"] = !frames.front().colour.empty();
    j["persons_per_frame"] = static_cast<double>(persons) / static_cast<double>(total);
    j["decode_median_ms"] = quantile(decode_ms, 0.5);
    j["decode_p99_ms"] = quantile(decode_ms, 0.99);
    for (int s = 0; s < kStages; ++s) {
      j[std::string(kStageNames[s]) + "_median_ms"] = quantile(samples[s], 0.5);
      j[std::string(kStageNames[s]) + "_p99_ms"] = quantile(samples[s], 0.99);
    }
    j["fps"] = static_cast<double>(total) / wall_s;
    j["cpu_fps"] = static_cast<double>(total) / cpu_s;
    j["peak_rss_mb"] = peak_rss;
    j["rss_after_decode_mb"] = decoded_rss;
    j["rss_early_frames"] = early_frames;
    j["rss_early_mb"] = early_rss;
    j["peak_rss_early_mb"] = early_peak;
    j["rss_end_mb"] = end_rss;
    if (o->json) {
      std::cout << j.dump() << "\n";
      return;
    }
    std::cout << fmt::format("bench: {} frames ({} decoded once, {} pass{}), {}x{}, search {}{}\n",
                             total, frames.size(), o->repeat, o->repeat == 1 ? "" : "es",
                             camera.pinhole.width, camera.pinhole.height, o->pipeline.search,
                             j["colour"].get<bool>() ? ", colour (face cue)" : "");
    std::cout << fmt::format("  persons/frame:  {:.2f}\n", j["persons_per_frame"].get<double>());
    std::cout << "  stage          median ms    p99 ms\n";
    std::cout << fmt::format("  {:<12} {:>11.3f} {:>9.3f}\n", "decode",
                             j["decode_median_ms"].get<double>(), j["decode_p99_ms"].get<double>());
    for (const char* s : kStageNames)
      std::cout << fmt::format("  {:<12} {:>11.3f} {:>9.3f}\n", s,
                               j[std::string(s) + "_median_ms"].get<double>(),
                               j[std::string(s) + "_p99_ms"].get<double>());
    std::cout << fmt::format(
        "  fps:            {:.1f} (pipeline, decoding excluded; {:.1f} per CPU second)\n",
        j["fps"].get<double>(), j["cpu_fps"].get<double>());
    std::cout << fmt::format(
        "  memory:         peak RSS {:.1f} MB; RSS after decoding {:.1f} MB, after {} frames "
        "{:.1f} MB, at the end {:.1f} MB\n",
        peak_rss, decoded_rss, early_frames, early_rss, end_rss);
  });
}

}  // namespace orient::cli
