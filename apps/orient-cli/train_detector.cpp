// orient-cli train-detector: trains the depth upper-body detector on labelled dataset folders.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "orient/depth_source.hpp"
#include "orient/detector_trainer.hpp"
#include "orient/error.hpp"
#include "orient/evaluation.hpp"
#include "orient/labels.hpp"

namespace orient::cli {
namespace {

struct LabelledSource {
  std::unique_ptr<DepthSource> source;
  std::map<std::int64_t, FrameLabel> labels;
};

/// A training frame: which source, which index in it, and its labelled people.
struct FrameRef {
  std::size_t source = 0;
  std::size_t index = 0;
  std::vector<PersonLabel> persons;
};

/// Positives are the people the detector is meant to find whole: a person mostly hidden behind
/// somebody teaches it what an occluder looks like, and one cut by the left or right border looks
/// like the half-person windows it must reject. Both are ignored (neither positive nor negative).
constexpr double kMinVisibleFraction = 0.5;

bool positive_example(const PersonLabel& p, const DepthFrame& frame, const Camera& camera) {
  const Box& b = *p.bbox;
  const cv::Rect view = sensor_region(frame.depth);
  if (b.x <= view.x + 0.5 || b.right() >= view.x + view.width - 0.5) return false;
  return !p.position_m || visible_fraction(frame, camera, b, *p.position_m) >= kMinVisibleFraction;
}

}  // namespace

void register_train_detector(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::vector<std::string> data;
    std::string out;
    std::string boxes_only;
    std::string verifier_only;
    bool no_verifier = false;
    DetectorTrainerParams params;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "train-detector", "Train the depth upper-body detector on labelled dataset folders");
  cmd->add_option("DATA", o->data,
                  "Labelled dataset folders, or folders of them (e.g. synth train's shard-NNN)")
      ->required();
  cmd->add_option("--out", o->out, "Model file to write")->required();
  cmd->add_option("--rounds", o->params.hard_negative_rounds, "Hard-negative mining rounds")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--seed", o->params.seed, "Seed of jitter and random negatives")
      ->capture_default_str();
  cmd->add_option("--jitter", o->params.jitter_copies,
                  "Jittered copies per ground-truth box (each also mirrored)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--proposal-negatives", o->params.proposal_negatives_per_frame,
                  "Negatives per frame from the detector's own candidate windows")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--random-negatives", o->params.random_negatives_per_frame,
                  "Random person-sized negatives per frame")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--box-ridge", o->params.box_regression_ridge,
                  "Ridge penalty of the box regression (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--boxes-only", o->boxes_only,
                  "Keep this model's SVM and only fit its box regression on DATA");
  cmd->add_option("--verifier-only", o->verifier_only,
                  "Keep this model's SVM and box regression and only fit its verifier on DATA");
  cmd->add_flag("--no-verifier", o->no_verifier, "Train no verifier (the linear stage alone)");
  cmd->callback([o, &g] {
    if (!o->verifier_only.empty() && (!o->boxes_only.empty() || o->no_verifier))
      throw CLI::ValidationError("--verifier-only excludes --boxes-only and --no-verifier");
    o->params.verifier = !o->no_verifier;
    std::vector<LabelledSource> sources;
    std::vector<FrameRef> refs;
    std::size_t unlabelled = 0, unboxed = 0;
    for (const std::string& dir : expand_dataset_folders(o->data)) {
      LabelledSource s;
      s.source = open_depth_source(dir);
      if (s.source->info().labels_path.empty()) throw BadInput(dir, "has no labels.jsonl");
      s.labels = read_labels(s.source->info().labels_path);
      const auto& numbers = s.source->info().frame_numbers;
      for (std::size_t i = 0; i < numbers.size(); ++i) {
        const auto it = s.labels.find(numbers[i]);
        if (it == s.labels.end()) {
          ++unlabelled;
          continue;
        }
        FrameRef r{sources.size(), i, it->second.persons};
        bool all_boxed = true;
        for (const PersonLabel& p : r.persons) all_boxed &= p.bbox.has_value();
        if (!all_boxed) {
          ++unboxed;
          continue;
        }
        refs.push_back(std::move(r));
      }
      sources.push_back(std::move(s));
    }
    std::cerr << "train-detector: " << refs.size() << " labelled frames from " << sources.size()
              << " folder(s)";
    if (unlabelled > 0) std::cerr << ", " << unlabelled << " unlabelled frames skipped";
    if (unboxed > 0) std::cerr << ", " << unboxed << " frames with a person without bbox skipped";
    std::cerr << "\n";
    if (refs.empty()) throw BadInput(o->data.front(), "no labelled frames to train on");

    std::size_t ignored = 0;  // counted on each frame's first load (mining loads it again)
    std::vector<bool> loaded(refs.size(), false);
    const TrainingFrameLoader load = [&](std::size_t k) {
      const FrameRef& r = refs[k];
      DepthSource& src = *sources[r.source].source;
      if (src.position() != r.index) src.seek(r.index);
      TrainingFrame t;
      if (!src.read(t.frame)) throw BadInput(src.info().path, "frame vanished while training");
      t.camera = src.camera();
      for (const PersonLabel& p : r.persons) {
        const bool positive = positive_example(p, t.frame, t.camera);
        (positive ? t.persons : t.ignored).push_back(*p.bbox);
        ignored += !positive && !loaded[k];
      }
      loaded[k] = true;
      return t;
    };
    std::optional<Progress> bar;
    std::string bar_label;
    const TrainingProgressCallback progress = [&](const TrainingProgress& p) {
      if (p.stage == TrainingProgress::Stage::training) {
        if (bar) bar->finish();
        bar.reset();
        bar_label.clear();
        if (!g.quiet)
          std::cerr << "train-detector: round " << p.round << ": SVM on " << p.positives
                    << " positives, " << p.negatives << " negatives\n";
        return;
      }
      const std::string label =
          p.stage == TrainingProgress::Stage::collecting ? std::string("train-detector collecting")
          : p.stage == TrainingProgress::Stage::boxes ? std::string("train-detector box regression")
          : p.stage == TrainingProgress::Stage::verifier
              ? std::string("train-detector verifier candidates")
              : "train-detector mining round " + std::to_string(p.round);
      if (!bar || label != bar_label) {
        if (bar) bar->finish();
        bar.emplace(label, p.frames, g);
        bar_label = label;
      }
      bar->update(p.frame);
    };
    const DetectorTrainer trainer(o->params);
    const TrainingResult result =
        !o->boxes_only.empty()      ? trainer.fit_box_regression(DetectorModel::load(o->boxes_only),
                                                                 refs.size(), load, progress)
        : !o->verifier_only.empty() ? trainer.fit_verifier(DetectorModel::load(o->verifier_only),
                                                           refs.size(), load, progress)
                                    : trainer.train(refs.size(), load, progress);
    if (bar) bar->finish();
    result.model.save(o->out);
    const TrainingSummary& s = result.summary;
    const bool full = o->boxes_only.empty() && o->verifier_only.empty();
    if (full) {
      std::cout << "frames:            " << s.frames << "\n"
                << "positives:         " << s.positives
                << " (jittered and mirrored copies included)\n"
                << "negatives:         " << s.negatives << " (hard negatives included)\n";
      std::cout << "hard negatives:    ";
      if (s.hard_negatives_per_round.empty()) std::cout << "none mined";
      for (std::size_t k = 0; k < s.hard_negatives_per_round.size(); ++k)
        std::cout << (k ? ", " : "") << "round " << k + 1 << ": " << s.hard_negatives_per_round[k];
      std::cout << "\n"
                << "skipped boxes:     " << s.skipped_boxes << " (no valid depth)\n"
                << "ignored people:    " << ignored
                << " (cut by a side border or under half the torso in view)\n"
                << "support vectors:   " << s.support_vectors << "\n"
                << "training accuracy: " << 100.0 * s.training_accuracy << " %\n";
    }
    if (o->verifier_only.empty())
      std::cout << "box regression:    " << s.box_samples << " detections, mean IoU "
                << s.box_iou_before << " -> " << s.box_iou_after << "\n";
    if (o->params.verifier && o->boxes_only.empty()) {
      std::cout << "verifier:          " << s.verifier_positives << " positive and "
                << s.verifier_negatives << " negative candidates, ";
      if (s.verifier_support_vectors > 0)
        std::cout << s.verifier_support_vectors << " support vectors\n";
      else
        std::cout << "none fitted (it needs both)\n";
    }
    std::cout << "model:             " << o->out << "\n";
  });
}

}  // namespace orient::cli
