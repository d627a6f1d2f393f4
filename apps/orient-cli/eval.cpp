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
#include "orient/dataset.hpp"
#include "orient/depth_source.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"
#include "orient/evaluation.hpp"
#include "orient/labels.hpp"
#include "orient/orientation_tracker.hpp"
#include "orient/world_tracker.hpp"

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

// Every labelled person's true floor velocity at each frame where they have labelled positions
// 0.1 s before and after: in W when the labels have world positions, else in G. Timestamps from
// frames.csv when it has them, else frame number / fps.
std::map<std::pair<std::int64_t, int>, Eigen::Vector2d> truth_velocities(
    const std::map<std::int64_t, FrameLabel>& labels, const std::string& dir, double fps) {
  std::map<std::int64_t, double> time;
  if (const fs::path csv = fs::path(dir) / "frames.csv"; fs::exists(csv))
    for (const FrameInfo& f : read_frames_csv(csv.string()).frames)
      if (f.timestamp_s) time[f.frame] = *f.timestamp_s;
  const auto time_of = [&](std::int64_t frame) {
    const auto it = time.find(frame);
    return it != time.end() ? it->second : static_cast<double>(frame) / fps;
  };
  std::map<int, std::map<std::int64_t, Eigen::Vector2d>> tracks;  // id -> frame -> floor (x, y)
  for (const auto& [frame, label] : labels)
    for (const PersonLabel& p : label.persons) {
      const std::optional<Eigen::Vector3d>& xyz = p.world_position_m ? p.world_position_m : p.position_m;
      if (xyz) tracks[p.id][frame] = xyz->head<2>();
    }
  const auto half = std::max<std::int64_t>(1, std::lround(0.1 * fps));
  std::map<std::pair<std::int64_t, int>, Eigen::Vector2d> out;
  for (const auto& [id, positions] : tracks)
    for (const auto& [frame, xy] : positions) {
      const auto before = positions.find(frame - half), after = positions.find(frame + half);
      if (before == positions.end() || after == positions.end()) continue;
      const double dt = time_of(frame + half) - time_of(frame - half);
      if (dt > 0.0) out[{frame, id}] = (after->second - before->second) / dt;
    }
  return out;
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
  OrientationEvaluator fused, measured, walking, world_yaw;
  const auto velocities = truth_velocities(labels, dir, camera.fps);
  const double min_speed = OrientationTrackerParams{}.min_speed_mps;
  double world_error_sum = 0.0;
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
        const PersonLabel& truth = label->second.persons[t];
        if (p && p->world_position_m && truth.world_position_m) {
          ++r.world_pairs;
          world_error_sum += (p->world_position_m->head<2>() - truth.world_position_m->head<2>()).norm();
        }
        if (truth.world_yaw_deg) world_yaw.add(*truth.world_yaw_deg, p ? p->world_yaw_deg : std::nullopt);
        // The truth velocity is in W when the labels have world positions: so is the estimate then.
        const auto v = velocities.find({frame.number, truth.id});
        if (truth.walking.value_or(false) && v != velocities.end() && v->second.norm() >= min_speed &&
            (!truth.world_position_m || frame.world_from_camera)) {
          const double heading =
              truth.world_position_m
                  ? ground_heading_in_world_deg(world_from_ground(*frame.world_from_camera, camera.ground))
                  : 0.0;
          std::optional<double> estimate;
          if (p && p->walking_direction_deg) estimate = wrap_deg(*p->walking_direction_deg + heading);
          walking.add(rad2deg(std::atan2(v->second.x(), -v->second.y())), estimate);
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
  r.walking = walking.metrics();
  r.world_yaw = world_yaw.metrics();
  if (r.world_pairs) r.mean_world_error_m = world_error_sum / static_cast<double>(r.world_pairs);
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
  if (r.walking.truths) print_orientation("walking direction (people walking):", r.walking);
  if (r.world_yaw.truths) {
    print_orientation("world yaw psi_W (tracked and fused):", r.world_yaw);
    std::cout << fmt::format("  world position:  mean {:.1f} cm (floor x, y in W; {} matches)\n",
                             100.0 * r.mean_world_error_m, r.world_pairs);
  }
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
        {"walking_direction", orientation_json(r.walking)},
        {"world_yaw", orientation_json(r.world_yaw)},
        {"world_position",
         {{"pairs", r.world_pairs},
          {"mean_error_m", r.world_pairs ? nlohmann::json(r.mean_world_error_m) : nlohmann::json()}}},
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
