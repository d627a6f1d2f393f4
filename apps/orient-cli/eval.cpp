// orient-cli eval: the whole pipeline scored against a folder's labels.jsonl: detection,
// orientation (fused and raw), position and speed; a confusion matrix and an
// orientation-over-time plot as PNG.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "detect_run.hpp"
#include "eval_common.hpp"
#include "orient/angles.hpp"
#include "orient/depth_source.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"
#include "orient/evaluation.hpp"
#include "orient/labels.hpp"

namespace orient::cli {
namespace {

namespace fs = std::filesystem;

nlohmann::json orientation_json(const OrientationMetrics& m) {
  return {{"truths", m.truths},
          {"matched", m.matched},
          {"maae_deg", m.maae_deg},
          {"median_error_deg", m.median_error_deg},
          {"accuracy_20", m.accuracy_20},
          {"accuracy_45", m.accuracy_45},
          {"class_accuracy", m.class_accuracy},
          {"flip_rate", m.flip_rate},
          {"confusion", m.confusion}};
}

void print_orientation(const std::string& title, const OrientationMetrics& m) {
  std::cout << title << "\n"
            << fmt::format("  MAAE:            {:.2f} deg (median {:.2f}; {} of {} person-frames "
                           "with an estimate)\n",
                           m.maae_deg, m.median_error_deg, m.matched, m.truths)
            << fmt::format("  within 20 / 45:  {:.2f} % / {:.2f} % (of all person-frames)\n",
                           100.0 * m.accuracy_20, 100.0 * m.accuracy_45)
            << fmt::format("  12-class:        {:.2f} %\n", 100.0 * m.class_accuracy)
            << fmt::format("  flips > 135 deg: {:.2f} %\n", 100.0 * m.flip_rate);
}

void write_png(const fs::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw BadInput(path.string(), "cannot write the PNG");
}

}  // namespace

EvalReport evaluate_folder(const std::string& dir, PipelineOptions& options,
                           const std::string& plots_dir, const GlobalOptions& g,
                           const EvalFrameCallback& on_frame) {
  auto source = open_depth_source(dir, options.face_cue);  // colour feeds the face cue
  const DepthSourceInfo& info = source->info();
  if (info.labels_path.empty()) throw BadInput(dir, "has no labels.jsonl to evaluate against");
  const std::map<std::int64_t, FrameLabel> labels = read_labels(info.labels_path);
  const Camera& camera = source->camera();
  const auto pipeline = make_pipeline(options, camera, true);
  const EvalScope scope;
  DetectionEvaluator detection;
  OrientationEvaluator fused, measured;
  EvalReport r;
  // Per ground-truth id: (frame, truth), (frame, fused), (frame, measured) for the plot.
  std::map<int, std::array<std::vector<std::pair<double, double>>, 3>> series;
  Progress progress("eval", source->size(), g);
  DepthFrame frame;
  while (source->read(frame)) {
    const PipelineStep step = pipeline->process(frame);
    ++r.frames;
    r.mean_ms.detector_ms += step.timings.detector_ms;
    r.mean_ms.tracker_ms += step.timings.tracker_ms;
    r.mean_ms.orientation_ms += step.timings.orientation_ms;
    r.mean_ms.total_ms += step.timings.total_ms;
    const auto label = labels.find(frame.number);
    if (on_frame) on_frame(frame, step, label != labels.end() ? &label->second : nullptr);
    if (label != labels.end()) {
      ++r.labelled;
      const std::vector<EvalTruth> truths = truths_of(label->second, frame, camera, scope);
      std::vector<EvalEstimate> estimates;
      for (const PersonEstimate& p : step.result.persons)
        estimates.push_back({p.bbox, 1.0, p.track_id, p.position_m});
      std::vector<int> estimate_of(truths.size(), -1);
      for (const auto& [t, e] : detection.add_frame(truths, estimates))
        estimate_of[t] = static_cast<int>(e);
      for (std::size_t t = 0; t < truths.size(); ++t) {
        const std::optional<double> alpha = label->second.persons[t].orientation_deg;
        if (truths[t].ignore || !alpha) continue;
        const PersonEstimate* p =
            estimate_of[t] >= 0 ? &step.result.persons[static_cast<std::size_t>(estimate_of[t])]
                                : nullptr;
        if (p && p->measured_orientation_deg &&
            std::find(step.face_flipped.begin(), step.face_flipped.end(), p->track_id) !=
                step.face_flipped.end()) {
          ++r.face_flips;
          r.face_flips_wrong += abs_diff_deg(*p->measured_orientation_deg, *alpha) > 90.0;
        }
        fused.add(*alpha, p ? p->orientation_deg : std::nullopt);
        measured.add(*alpha, p ? p->measured_orientation_deg : std::nullopt);
        auto& s = series[truths[t].id];
        const double x = static_cast<double>(frame.number);
        s[0].emplace_back(x, *alpha);
        if (p && p->orientation_deg) s[1].emplace_back(x, *p->orientation_deg);
        if (p && p->measured_orientation_deg) s[2].emplace_back(x, *p->measured_orientation_deg);
      }
    }
    progress.tick();
  }
  progress.finish();
  if (r.labelled == 0) throw BadInput(info.labels_path, "labels none of the folder's frames");
  r.detection = detection.metrics();
  r.fused = fused.metrics();
  r.measured = measured.metrics();
  const double n = static_cast<double>(r.frames);
  r.mean_ms.detector_ms /= n;
  r.mean_ms.tracker_ms /= n;
  r.mean_ms.orientation_ms /= n;
  r.mean_ms.total_ms /= n;

  if (plots_dir.empty()) return r;
  fs::create_directories(plots_dir);
  std::vector<std::string> classes;
  for (int k = 0; k < 12; ++k) classes.push_back(fmt::format("{:g}", class_angle_deg(k)));
  const fs::path confusion = fs::path(plots_dir) / "confusion.png";
  write_png(confusion, draw_confusion_matrix(r.fused.confusion, classes,
                                             "12-class confusion (fused orientation), rows = truth"));
  r.plots.push_back(confusion.string());
  // The person seen longest.
  const auto longest = std::max_element(series.begin(), series.end(), [](auto& a, auto& b) {
    return a.second[0].size() < b.second[0].size();
  });
  if (longest != series.end()) {
    const auto& s = longest->second;
    const fs::path plot = fs::path(plots_dir) / "orientation.png";
    write_png(plot, plot_angles({{"truth", {255, 255, 255}, s[0], false},
                                 {"fused", {0, 200, 0}, s[1], false},
                                 {"measured", {0, 160, 255}, s[2], true}},
                                fmt::format("orientation of person {} (deg)", longest->first),
                                "frame"));
    r.plots.push_back(plot.string());
  }
  return r;
}

void print_report(const EvalReport& r, const PipelineOptions& options) {
  std::cout << "models:          " << options.model << ", " << options.orientation_model << "\n"
            << "frames:          " << r.frames << " (" << r.labelled << " labelled)\n";
  print_metrics("detection (reported persons, IoU >= 0.5):", r.detection, false, true);
  print_orientation("orientation (tracked and fused):", r.fused);
  print_orientation("orientation (this frame's regressor output):", r.measured);
  const PipelineTimings& t = r.mean_ms;
  std::cout << fmt::format(
      "time:            {:.3f} ms/frame (detector {:.3f}, tracker {:.3f}, orientation {:.3f}), "
      "{:.0f} frames/s\n",
      t.total_ms, t.detector_ms, t.tracker_ms, t.orientation_ms,
      t.total_ms > 0.0 ? 1000.0 / t.total_ms : 0.0);
  std::cout << fmt::format("face cue:        turned {} regressor angles by 180 deg, {} of them wrongly\n",
                           r.face_flips, r.face_flips_wrong);
  for (const std::string& w : r.plots) std::cout << "wrote:           " << w << "\n";
}

void register_eval(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string dir;
    std::string plots = "eval-out";
    bool json = false;
    PipelineOptions pipeline;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Score the whole pipeline (detection, orientation, position, speed) against labels");
  cmd->add_option("DIR", o->dir, "Labelled dataset folder")->required();
  cmd->add_option("--plots", o->plots,
                  "Folder for confusion.png and orientation.png ('' = none)")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object instead of text");
  add_pipeline_options(*cmd, o->pipeline, true);
  cmd->callback([o, &g] {
    const EvalReport r = evaluate_folder(o->dir, o->pipeline, o->plots, g);
    if (!o->json) {
      std::cout << "folder:          " << o->dir << "\n";
      print_report(r, o->pipeline);
      return;
    }
    const PipelineTimings& t = r.mean_ms;
    const nlohmann::json j = {
        {"folder", o->dir},
        {"detector_model", o->pipeline.model},
        {"orientation_model", o->pipeline.orientation_model},
        {"frames", r.frames},
        {"labelled_frames", r.labelled},
        {"detection", metrics_json(r.detection, false)},
        {"orientation", orientation_json(r.fused)},
        {"measured_orientation", orientation_json(r.measured)},
        {"ms_per_frame",
         {{"detector", t.detector_ms},
          {"tracker", t.tracker_ms},
          {"orientation", t.orientation_ms},
          {"total", t.total_ms}}},
        {"fps", t.total_ms > 0.0 ? 1000.0 / t.total_ms : 0.0},
        {"face_cue", {{"flips", r.face_flips}, {"wrong_flips", r.face_flips_wrong}}},
        {"plots", r.plots}};
    std::cout << j.dump(2) << "\n";
  });
}

}  // namespace orient::cli
