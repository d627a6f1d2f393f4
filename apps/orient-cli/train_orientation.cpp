// orient-cli train-orientation: trains an orientation regressor on labelled dataset folders.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "orient/depth_source.hpp"
#include "orient/detector.hpp"
#include "orient/error.hpp"
#include "orient/hog_regressor.hpp"
#include "orient/labels.hpp"
#include "orient/profile_regressor.hpp"

namespace orient::cli {
namespace {

// People this far ahead (G y of the labelled position) are trained on: nearer, the box is cut by
// the image; farther, the depth is too coarse to tell much.
constexpr double kMinDistanceM = 1.0;
constexpr double kMaxDistanceM = 4.5;
// A detector's box stands for a labelled person when it overlaps the label's box this much.
constexpr double kMinDetectionIou = 0.5;

/// A training frame: which source, which index in it, its people's boxes and orientations.
struct FrameRef {
  std::size_t source = 0;
  std::size_t index = 0;
  std::vector<Box> boxes;
  std::vector<double> orientations_deg;
};

}  // namespace

void register_train_orientation(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::vector<std::string> data;
    std::string out;
    std::string method = "hog";
    std::string detector;
    HogRegressorParams hog;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("train-orientation",
                                     "Train an orientation regressor on labelled dataset folders");
  cmd->add_option("DATA", o->data,
                  "Labelled dataset folders, or folders of them (e.g. synth train's shard-NNN)")
      ->required();
  cmd->add_option("--out", o->out, "Model file to write")->required();
  cmd->add_option("--method", o->method,
                  "hog: the default (HOG + coarse range, RBF SVRs on sin/cos); profile-svc, "
                  "profile-svr: the 000 document's 12-class C-SVC / linear SVR on three depth "
                  "profiles")
      ->check(CLI::IsMember({"hog", "profile-svc", "profile-svr"}))
      ->capture_default_str();
  cmd->add_option("--max-samples", o->hog.max_samples,
                  "hog: training samples at most (mirrored copies included)")
      ->capture_default_str();
  cmd->add_option("--components", o->hog.components,
                  "hog: principal components the standardised features are projected onto")
      ->capture_default_str();
  cmd->add_option("--gamma-scale", o->hog.gamma_scale, "hog: RBF gamma = this / raw feature count")
      ->capture_default_str();
  cmd->add_option("--basis", o->hog.basis_size,
                  "hog: 0 = epsilon-SVRs keeping every support vector; N = kernel ridge "
                  "regression on N k-means centres (a small, fast model)")
      ->capture_default_str();
  cmd->add_option("--ridge", o->hog.ridge, "hog with --basis N: the kernel ridge penalty")
      ->capture_default_str();
  cmd->add_flag("!--range-crops", o->hog.virtual_camera,
                "hog: compute the features from the range crop of the source image instead of "
                "each box's virtual camera crop (an off-axis person seen as if on the optical "
                "axis; docs/virtual-camera.md); the model file records it");
  cmd->add_option("--detector", o->detector,
                  "Also train on the boxes this detector model finds around the labelled people "
                  "(IoU >= 0.5 with the label's box): the regressor then knows the detector's "
                  "framing");
  cmd->callback([o, &g] {
    std::vector<std::unique_ptr<DepthSource>> sources;
    std::vector<FrameRef> refs;
    std::size_t people = 0;
    for (const std::string& dir : expand_dataset_folders(o->data)) {
      auto src = open_depth_source(dir);
      if (src->info().labels_path.empty()) throw BadInput(dir, "has no labels.jsonl");
      const auto labels = read_labels(src->info().labels_path);
      const auto& numbers = src->info().frame_numbers;
      for (std::size_t i = 0; i < numbers.size(); ++i) {
        const auto it = labels.find(numbers[i]);
        if (it == labels.end()) continue;
        FrameRef r{sources.size(), i, {}, {}};
        for (const PersonLabel& p : it->second.persons) {
          if (!p.bbox || !p.orientation_deg || !p.position_m) continue;
          if (p.position_m->y() < kMinDistanceM || p.position_m->y() > kMaxDistanceM) continue;
          r.boxes.push_back(*p.bbox);
          r.orientations_deg.push_back(*p.orientation_deg);
        }
        people += r.boxes.size();
        if (!r.boxes.empty()) refs.push_back(std::move(r));
      }
      sources.push_back(std::move(src));
    }
    if (!g.quiet)
      std::cerr << "train-orientation: " << people << " people " << kMinDistanceM << "-"
                << kMaxDistanceM << " m away in " << refs.size() << " frames of " << sources.size()
                << " folder(s)\n";
    if (refs.empty()) throw BadInput(o->data.front(), "no labelled people to train on");

    std::unique_ptr<HogDepthDetector> detector;
    if (!o->detector.empty())
      detector = HogDepthDetector::create({}, DetectorModel::load(o->detector));
    std::size_t detected = 0;
    const OrientationFrameLoader load = [&](std::size_t k) {
      const FrameRef& r = refs[k];
      DepthSource& src = *sources[r.source];
      if (src.position() != r.index) src.seek(r.index);
      OrientationTrainingFrame t;
      if (!src.read(t.frame)) throw BadInput(src.info().path, "frame vanished while training");
      t.camera = src.camera();
      t.boxes = r.boxes;
      t.orientations_deg = r.orientations_deg;
      if (detector) {
        const std::vector<Detection> found = detector->detect(t.frame, t.camera);
        for (std::size_t p = 0; p < r.boxes.size(); ++p) {
          const Box* best = nullptr;
          double best_iou = kMinDetectionIou;
          for (const Detection& d : found) {
            const double v = iou(d.box, r.boxes[p]);
            if (v >= best_iou) {
              best_iou = v;
              best = &d.box;
            }
          }
          if (!best) continue;
          t.boxes.push_back(*best);
          t.orientations_deg.push_back(r.orientations_deg[p]);
          ++detected;
        }
      }
      return t;
    };
    Progress bar("train-orientation features", refs.size(), g);
    bool announced = false;
    const OrientationTrainingProgress progress = [&](std::size_t done, std::size_t total) {
      bar.update(done);
      if (done == total && !announced) {
        bar.finish();
        announced = true;
        if (!g.quiet)
          std::cerr << "train-orientation: "
                    << (o->method == "hog" && o->hog.basis_size > 0 ? "kernel ridge" : "libsvm")
                    << "\n";
      }
    };
    std::cout << "method:            " << o->method << "\n"
              << "people:            " << people << "\n";
    const auto report_detected = [&] {
      if (detector) std::cout << "detector boxes:    " << detected << " (IoU >= 0.5)\n";
    };
    if (o->method == "hog") {
      const auto model = HogRegressor::train(o->hog, refs.size(), load, progress);
      model->save(o->out);
      report_detected();
      std::cout << "features:          " << model->feature_count() << "\n"
                << (o->hog.basis_size > 0 ? "basis vectors:     " : "support vectors:   ")
                << model->support_vectors() << "\n";
    } else {
      ProfileRegressorParams p;
      p.method = o->method == "profile-svc" ? ProfileRegressorParams::Method::svc12
                                            : ProfileRegressorParams::Method::svr;
      const auto model = ProfileRegressor::train(p, refs.size(), load, progress);
      model->save(o->out);
      report_detected();
      std::cout << "training samples:  " << model->training_samples() << "\n";
    }
    std::cout << "model:             " << o->out << "\n";
  });
}

}  // namespace orient::cli
