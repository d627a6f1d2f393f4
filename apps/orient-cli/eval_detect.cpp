// orient-cli eval-detect: the detection pipeline scored against a folder's labels.jsonl, and
// optionally OpenCV's HOG people detector on the same frames for comparison.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "commands.hpp"
#include "detect_run.hpp"
#include "eval_common.hpp"
#include "orient/depth_source.hpp"
#include "orient/error.hpp"
#include "orient/evaluation.hpp"
#include "orient/labels.hpp"
#include "orient/position.hpp"

namespace orient::cli {
namespace {

/// OpenCV's default people detector (Dalal-Triggs HOG + linear SVM, 64x128 full-body windows).
/// Its full-body box is mapped to the upper-body box of docs/formats.md: the INRIA person spans
/// rows 12.5-87.5 % of the window, head top to hips is the upper 48 % of the person, and the
/// upper body is 36 % of the person's height wide.
class PeerHog {
 public:
  PeerHog() { hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector()); }

  std::vector<EvalEstimate> detect(const DepthFrame& frame, double& ms) const {
    cv::Mat grey;
    if (!frame.colour.empty()) {
      cv::cvtColor(frame.colour, grey, cv::COLOR_BGR2GRAY);
    } else {
      // Depth as 8-bit grey: near bright, far dark over 0.5-6 m, no reading black.
      const cv::Mat m = frame.metres();
      m.convertTo(grey, CV_8U, -255.0 / 5.5, 255.0 * 6.0 / 5.5);
      grey.setTo(0, m <= 0.0f);
    }
    std::vector<cv::Rect> found;
    std::vector<double> weights;
    const auto t0 = std::chrono::steady_clock::now();
    hog_.detectMultiScale(grey, found, weights);
    ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::vector<EvalEstimate> out;
    for (std::size_t k = 0; k < found.size(); ++k) {
      const double person_h = 0.75 * found[k].height;
      const double top = found[k].y + 0.125 * found[k].height;
      const double cx = found[k].x + 0.5 * found[k].width;
      EvalEstimate& e = out.emplace_back();
      e.box = Box{cx - 0.18 * person_h, top, 0.36 * person_h, 0.48 * person_h};
      e.score = k < weights.size() ? weights[k] : 0.0;
    }
    return out;
  }

 private:
  cv::HOGDescriptor hog_;
};

}  // namespace

void register_eval_detect(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string dir;
    bool json = false;
    bool peer = false;
    PipelineOptions detect;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "eval-detect", "Score the detector and tracker against a labelled dataset folder");
  cmd->add_option("DIR", o->dir, "Labelled dataset folder")->required();
  cmd->add_flag("--json", o->json, "Print the figures as one JSON object");
  cmd->add_flag("--peer-opencv", o->peer,
                "Also run OpenCV's HOG people detector (colour frames if present, else depth)");
  add_pipeline_options(*cmd, o->detect, false);
  cmd->callback([o, &g] {
    auto source = open_depth_source(o->dir, o->peer);
    const DepthSourceInfo& info = source->info();
    if (info.labels_path.empty()) throw BadInput(o->dir, "has no labels.jsonl to evaluate against");
    const std::map<std::int64_t, FrameLabel> labels = read_labels(info.labels_path);
    const Camera& camera = source->camera();
    const auto pipeline = make_pipeline(o->detect, camera, false);
    const EvalScope scope;
    DetectionEvaluator detector_eval, tracker_eval, peer_eval;
    std::optional<PeerHog> peer;
    if (o->peer) peer.emplace();
    std::size_t labelled = 0;
    double detect_ms = 0.0, track_ms = 0.0, peer_ms = 0.0;
    Progress progress("eval-detect", source->size(), g);
    DepthFrame frame;
    while (source->read(frame)) {
      const PipelineStep step = pipeline->process(frame);
      detect_ms += step.timings.detector_ms;
      track_ms += step.timings.tracker_ms;
      const auto label = labels.find(frame.number);
      std::vector<Box> truth_boxes;
      if (label != labels.end()) {
        ++labelled;
        const std::vector<EvalTruth> truths = truths_of(label->second, frame, camera, scope);
        for (const EvalTruth& t : truths)
          if (t.box) truth_boxes.push_back(*t.box);
        std::vector<EvalEstimate> dets;
        for (const Detection& d : step.detections) {
          EvalEstimate& e = dets.emplace_back();
          e.box = d.box;
          e.score = d.score;
          e.position_m = torso_centre_g(d.box, d.depth_m, camera);
        }
        detector_eval.add_frame(truths, dets);
        std::vector<EvalEstimate> tracked;
        for (const PersonEstimate& p : step.result.persons) {
          EvalEstimate& e = tracked.emplace_back();
          e.box = p.bbox;
          e.score = 1.0;
          e.track_id = p.track_id;
          e.position_m = p.position_m;
        }
        tracker_eval.add_frame(truths, tracked);
        if (peer) {
          double ms = 0.0;
          peer_eval.add_frame(truths, peer->detect(frame, ms));
          peer_ms += ms;
        }
      }
      if (!o->detect.overlay_dir.empty())
        write_overlay(o->detect.overlay_dir, frame, step.result, truth_boxes);
      progress.tick();
    }
    progress.finish();
    const std::size_t frames = source->size();
    if (labelled == 0) throw BadInput(info.labels_path, "labels none of the folder's frames");
    const double n = static_cast<double>(frames);
    const double ours_ms = (detect_ms + track_ms) / n;
    const DetectionMetrics dm = detector_eval.metrics(), tm = tracker_eval.metrics();
    if (o->json) {
      nlohmann::json j = {
          {"folder", o->dir},
          {"model", o->detect.model},
          {"search", o->detect.search},
          {"frames", frames},
          {"labelled_frames", labelled},
          {"unlabelled_frames", frames - labelled},
          {"scope",
           {{"min_distance_m", scope.min_distance_m},
            {"max_distance_m", scope.max_distance_m},
            {"box_cut_by_view", false},
            {"min_visible_fraction", scope.min_visible_fraction}}},
          {"detector", metrics_json(dm, true)},
          {"tracker", metrics_json(tm, false)},
          {"ms_per_frame",
           {{"detector", detect_ms / n}, {"tracker", track_ms / n}, {"total", ours_ms}}}};
      if (peer) {
        const double pm = peer_ms / static_cast<double>(labelled);
        j["peer_opencv"] = metrics_json(peer_eval.metrics(), true);
        j["peer_opencv"]["ms_per_frame"] = pm;
        j["peer_opencv"]["input"] = info.has_colour ? "colour" : "depth as 8-bit";
        j["peer_opencv"]["speed_ratio"] = ours_ms > 0.0 ? pm / ours_ms : 0.0;
      }
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "folder:          " << o->dir << "\n"
              << "model:           " << o->detect.model << " (search " << o->detect.search
              << ")\n"
              << "frames:          " << frames << " (" << labelled << " labelled";
    if (labelled < frames) std::cout << ", " << frames - labelled << " unlabelled not evaluated";
    std::cout << ")\n"
              << fmt::format(
                     "scope:           people {:.1f}-{:.1f} m ahead, upper-body box not cut by "
                     "the view, at least {:.0f} % of the torso in view\n",
                     scope.min_distance_m, scope.max_distance_m,
                     100.0 * scope.min_visible_fraction);
    print_metrics("detector (every detection, IoU >= 0.5):", dm, true, false);
    print_metrics(
        fmt::format("tracker (reported persons: confirmed after {} hits):", o->detect.min_hits), tm,
        false, true);
    std::cout << fmt::format("time:            {:.3f} ms/frame (detector {:.3f}, tracker {:.3f})\n",
                             ours_ms, detect_ms / n, track_ms / n);
    if (peer) {
      const DetectionMetrics pm = peer_eval.metrics();
      const double peer_frame_ms = peer_ms / static_cast<double>(labelled);
      print_metrics(fmt::format("OpenCV HOG people detector (on {}):",
                                info.has_colour ? "colour" : "depth as 8-bit"),
                    pm, true, false);
      std::cout << fmt::format("  time:            {:.2f} ms/frame ({:.0f}x ours)\n", peer_frame_ms,
                               ours_ms > 0.0 ? peer_frame_ms / ours_ms : 0.0);
    }
  });
}

}  // namespace orient::cli
