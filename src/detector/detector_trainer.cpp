#include "orient/detector_trainer.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <utility>

#include "../tracker/position.hpp"
#include "depth_window.hpp"
#include "hog_features.hpp"
#include "orient/error.hpp"
#include "proposals.hpp"
#include "svm_model.hpp"
#include "verifier.hpp"

namespace orient {
namespace {

// Mining and the box regression look at every height the cascade passes, not the climb's few:
// a hard negative the climb skips on this model may be the one it climbs to on the next.
HogDepthDetectorParams every_height(HogDepthDetectorParams p) {
  p.climb_scales = false;
  return p;
}

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("DetectorTrainerParams.") + field + " " + why);
}

double max_iou(const Box& b, const std::vector<Box>& truth) {
  double best = 0.0;
  for (const Box& t : truth) best = std::max(best, iou(b, t));
  return best;
}

// Everything one training run accumulates.
class SampleSet {
 public:
  SampleSet(const DetectorTrainerParams& p, const TrainingProgressCallback& progress)
      : p_(p), progress_(progress), hog_(p.detector.layout), rng_(p.seed) {}

  void collect(const TrainingFrame& f) {
    const detail::DepthAccess depth = detail::viewed_depth(f.frame);
    for (const Box& truth : f.persons) add_positives(depth, f.camera, truth);
    add_negatives(depth, f);
  }

  std::size_t mine(const HogDepthDetector& detector, const TrainingFrame& f) {
    std::vector<Detection> hard;
    for (const Detection& d : detector.score_windows(f.frame, f.camera))
      if (d.score >= p_.detector.score_threshold && !near_a_person(d.box, f)) hard.push_back(d);
    std::sort(hard.begin(), hard.end(),
              [](const Detection& a, const Detection& b) { return a.score > b.score; });
    if (static_cast<int>(hard.size()) > p_.max_hard_negatives_per_frame)
      hard.resize(static_cast<std::size_t>(p_.max_hard_negatives_per_frame));
    const detail::DepthAccess depth = detail::viewed_depth(f.frame);
    std::size_t added = 0;
    for (const Detection& d : hard) added += add(depth, d.box, -1, false);
    return added;
  }

  detail::LinearSvm fit(int round) {
    report(TrainingProgress::Stage::training, round, 0, 0);
    return detail::train_linear_svm(features_, labels_, {p_.svm_c, p_.svm_eps});
  }

  double accuracy(const DetectorModel& model) const {
    std::size_t right = 0;
    for (std::size_t i = 0; i < features_.size(); ++i)
      right += (model.score(features_[i]) > 0.0) == (labels_[i] > 0);
    return features_.empty() ? 0.0 : static_cast<double>(right) / features_.size();
  }

  void report(TrainingProgress::Stage stage, int round, std::size_t frame, std::size_t frames) {
    if (progress_) progress_({stage, round, frame, frames, positives_, negatives_});
  }

  std::size_t positives() const { return positives_; }
  std::size_t negatives() const { return negatives_; }
  std::size_t skipped() const { return skipped_; }

 private:
  double aspect() const {
    return static_cast<double>(p_.detector.layout.window_width_px) /
           p_.detector.layout.window_height_px;
  }

  // A ground-truth box becomes the window the detector would place on it: its top and height,
  // the window's aspect, centred on the box.
  Box window_on(double cx, double top, double h) const {
    const double w = aspect() * h;
    return {cx - 0.5 * w, top, w, h};
  }

  // The window the detector would place on this person. A box cut by the top of the image hides
  // the head top, so its window is placed as the detector places one on a cut blob: from the
  // assumed head height at the person's floor position, reaching above the image.
  std::optional<Box> window_for(const detail::DepthAccess& depth, const Camera& camera,
                                const Box& truth) const {
    if (truth.y > 0.5) return window_on(truth.cx(), truth.y, truth.h);
    const HogDepthDetectorParams& dp = p_.detector;
    const std::optional<double> z = detail::torso_surface_depth(depth, camera, truth, dp.position);
    if (!z) return std::nullopt;
    const Eigen::Vector3d g = camera.ground.to_ground(
        camera.pinhole.back_project(truth.cx() - 0.5, truth.cy() - 0.5, *z));
    return detail::window_at(camera, g.x(), g.y(), dp.cut_head_top_m,
                             0.5 * (dp.min_body_height_m + dp.max_body_height_m), truth.cx(),
                             dp.layout);
  }

  void add_positives(const detail::DepthAccess& depth, const Camera& camera, const Box& truth) {
    const std::optional<Box> base = truth.empty() ? std::nullopt : window_for(depth, camera, truth);
    if (!base || !add(depth, *base, 1, p_.mirror)) {
      ++skipped_;
      return;
    }
    std::normal_distribution<double> shift(0.0, p_.jitter_shift_rel * base->h);
    std::uniform_real_distribution<double> scale(1.0 - p_.jitter_scale_rel,
                                                 1.0 + p_.jitter_scale_rel);
    for (int k = 0; k < p_.jitter_copies; ++k) {
      const double dx = shift(rng_), dy = shift(rng_), s = scale(rng_);
      add(depth, window_on(base->cx() + dx, base->y + dy, base->h * s), 1, p_.mirror);
    }
  }

  // A window on a positive or on an ignored person is no negative.
  bool near_a_person(const Box& b, const TrainingFrame& f) const {
    return max_iou(b, f.persons) > p_.negative_max_iou ||
           max_iou(b, f.ignored) > p_.negative_max_iou;
  }

  void add_negatives(const detail::DepthAccess& depth, const TrainingFrame& f) {
    const HogDepthDetectorParams& dp = p_.detector;
    std::vector<Box> candidates;
    const std::vector<Box> proposed =
        dp.search == SearchMode::depth_guided
            ? detail::flatten(detail::depth_guided_windows(depth, f.camera, dp))
            : detail::multiscale_windows(depth.width(), depth.height(), f.camera, dp);
    for (const Box& b : proposed)
      if (!near_a_person(b, f)) candidates.push_back(b);
    std::shuffle(candidates.begin(), candidates.end(), rng_);
    int taken = 0;
    for (const Box& b : candidates) {
      if (taken >= p_.proposal_negatives_per_frame) break;
      taken += add(depth, b, -1, false);
    }

    // Random person-sized windows around random valid pixels (the pixel lands in the window's
    // reference region, so the window is normalised to that pixel's surface).
    const HogDepthLayout& lay = dp.layout;
    std::uniform_int_distribution<int> col(0, depth.width() - 1), row(0, depth.height() - 1);
    std::uniform_real_distribution<double> body(dp.min_body_height_m, dp.max_body_height_m);
    std::uniform_real_distribution<double> fx(lay.reference_left_rel, lay.reference_right_rel);
    std::uniform_real_distribution<double> fy(lay.reference_top_rel, lay.reference_bottom_rel);
    taken = 0;
    for (int attempt = 0;
         attempt < 20 * p_.random_negatives_per_frame && taken < p_.random_negatives_per_frame;
         ++attempt) {
      const int u = col(rng_), v = row(rng_);
      const float z = depth.at_unchecked(u, v);
      if (!(z >= dp.min_range_m && z <= dp.max_range_m)) continue;
      const double h = f.camera.pinhole.fy * body(rng_) / z, w = aspect() * h;
      const Box b{u - fx(rng_) * w, v - fy(rng_) * h, w, h};
      if (near_a_person(b, f)) continue;
      taken += add(depth, b, -1, false);
    }
  }

  // Adds the window's features (and its mirror's); false when it has no valid reference depth.
  bool add(const detail::DepthAccess& depth, const Box& window, int label, bool mirrored) {
    if (!detail::sample_depth_window(depth, window, p_.detector.layout, sample_)) return false;
    push(sample_.image, label);
    if (mirrored) {
      cv::flip(sample_.image, flipped_, 1);
      push(flipped_, label);
    }
    return true;
  }

  void push(const cv::Mat& image, int label) {
    features_.emplace_back();
    hog_.compute(image, features_.back());
    labels_.push_back(label);
    (label > 0 ? positives_ : negatives_) += 1;
  }

  const DetectorTrainerParams& p_;
  const TrainingProgressCallback& progress_;
  detail::HogComputer hog_;
  std::mt19937 rng_;
  detail::WindowSample sample_;
  cv::Mat flipped_;
  std::vector<std::vector<float>> features_;
  std::vector<int> labels_;
  std::size_t positives_ = 0, negatives_ = 0, skipped_ = 0;
};

// The box regression's samples: a detection's window features (and its mirror's) against the
// corrections that move its box onto the ground truth it overlaps most.
class BoxSamples {
 public:
  explicit BoxSamples(const HogDepthLayout& layout) : layout_(layout), hog_(layout) {}

  void collect(const HogDepthDetector& detector, const TrainingFrame& f, double min_iou) {
    const detail::DepthAccess depth = detail::viewed_depth(f.frame);
    for (const Detection& d : detector.detect(f.frame, f.camera)) {
      const Box* truth = nullptr;
      double best = min_iou;
      for (const Box& t : f.persons)
        if (const double v = iou(d.box, t); v >= best) best = v, truth = &t;
      if (!truth || !detail::sample_depth_window(depth, d.window, layout_, sample_)) continue;
      const std::array<double, 4> t = BoxRegression::targets(d.box, *truth);
      push(sample_.image, t);
      cv::flip(sample_.image, flipped_, 1);
      push(flipped_, {-t[0], t[1], t[2], t[3]});
      boxes_.push_back({d.box, *truth});
    }
  }

  std::size_t size() const { return boxes_.size(); }

  // Ridge regression on [features, 1]: (X'X + lambda D) W = X'Y, D = I without the constant.
  BoxRegression fit(double ridge) const {
    const Eigen::Index n = static_cast<Eigen::Index>(features_.size());
    const Eigen::Index d = static_cast<Eigen::Index>(features_.front().size()) + 1;
    Eigen::MatrixXd x(n, d), y(n, 4);
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::vector<float>& f = features_[static_cast<std::size_t>(i)];
      for (Eigen::Index j = 0; j + 1 < d; ++j) x(i, j) = f[static_cast<std::size_t>(j)];
      x(i, d - 1) = 1.0;
      for (Eigen::Index k = 0; k < 4; ++k) y(i, k) = targets_[static_cast<std::size_t>(i)][k];
    }
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(d, d);
    a.selfadjointView<Eigen::Lower>().rankUpdate(x.transpose());
    a.diagonal().head(d - 1).array() += ridge;
    const Eigen::MatrixXd w = a.selfadjointView<Eigen::Lower>().ldlt().solve(x.transpose() * y);
    BoxRegression r;
    for (Eigen::Index k = 0; k < 4; ++k)
      for (Eigen::Index j = 0; j < d; ++j) r.weights.push_back(w(j, k));
    return r;
  }

  // Mean IoU of the samples' boxes with their truths, corrected by `r` (none: as detected).
  double mean_iou(const BoxRegression& r) const {
    double sum = 0.0;
    for (std::size_t i = 0; i < boxes_.size(); ++i)
      sum += iou(r.apply(features_[2 * i], boxes_[i].first), boxes_[i].second);
    return boxes_.empty() ? 0.0 : sum / static_cast<double>(boxes_.size());
  }

 private:
  void push(const cv::Mat& image, const std::array<double, 4>& t) {
    features_.emplace_back();
    hog_.compute(image, features_.back());
    targets_.push_back(t);
  }

  const HogDepthLayout& layout_;
  detail::HogComputer hog_;
  detail::WindowSample sample_;
  cv::Mat flipped_;
  std::vector<std::vector<float>> features_;
  std::vector<std::array<double, 4>> targets_;
  std::vector<std::pair<Box, Box>> boxes_;  // (detected, truth) per unmirrored sample
};

// The verifier's samples: the candidates of the linear stage's relaxed search, labelled.
class VerifierSamples {
 public:
  VerifierSamples(const HogDepthLayout& layout, double negative_max_iou)
      : layout_(layout), hog_(layout), negative_max_iou_(negative_max_iou) {}

  void collect(const HogDepthDetector& detector, const TrainingFrame& f) {
    const detail::DepthAccess depth = detail::viewed_depth(f.frame);
    for (const Detection& d : detector.detect(f.frame, f.camera)) {
      const double person = max_iou(d.box, f.persons);
      int label = 0;
      if (person >= kPositiveIou)
        label = 1;
      else if (person <= negative_max_iou_ && max_iou(d.box, f.ignored) <= negative_max_iou_)
        label = -1;
      if (label == 0 || !detail::sample_depth_window(depth, d.window, layout_, sample_)) continue;
      features_.emplace_back();
      hog_.compute(sample_.image, features_.back());
      scores_.push_back(d.score);
      labels_.push_back(label);
      (label > 0 ? positives_ : negatives_) += 1;
    }
  }

  DetectorVerifier fit(const DetectorTrainerParams& p) const {
    return detail::fit_verifier(features_, scores_, labels_, p.verifier_search,
                                {p.verifier_components, p.verifier_gamma, p.verifier_c});
  }

  std::size_t positives() const { return positives_; }
  std::size_t negatives() const { return negatives_; }

 private:
  static constexpr double kPositiveIou = 0.5;  // the evaluation's match
  const HogDepthLayout& layout_;
  detail::HogComputer hog_;
  double negative_max_iou_;
  detail::WindowSample sample_;
  std::vector<std::vector<float>> features_;
  std::vector<double> scores_;
  std::vector<int> labels_;
  std::size_t positives_ = 0, negatives_ = 0;
};

TrainingFrame checked(const TrainingFrameLoader& load, std::size_t i) {
  TrainingFrame f = load(i);
  try {
    detail::check_frame(f.frame, f.camera);
  } catch (const BadInput& e) {
    throw BadInput("training frame " + std::to_string(i), e.reason());
  }
  return f;
}

}  // namespace

void DetectorTrainerParams::validate() const {
  detector.validate();
  require(std::isfinite(svm_c) && svm_c > 0.0, "svm_c", "must be positive");
  require(std::isfinite(svm_eps) && svm_eps > 0.0, "svm_eps", "must be positive");
  require(jitter_copies >= 0, "jitter_copies", "must be non-negative");
  require(std::isfinite(jitter_shift_rel) && jitter_shift_rel >= 0.0 && jitter_shift_rel < 0.5,
          "jitter_shift_rel", "must be in [0, 0.5)");
  require(std::isfinite(jitter_scale_rel) && jitter_scale_rel >= 0.0 && jitter_scale_rel < 0.5,
          "jitter_scale_rel", "must be in [0, 0.5)");
  require(proposal_negatives_per_frame >= 0, "proposal_negatives_per_frame",
          "must be non-negative");
  require(random_negatives_per_frame >= 0, "random_negatives_per_frame", "must be non-negative");
  require(std::isfinite(negative_max_iou) && negative_max_iou >= 0.0 && negative_max_iou < 1.0,
          "negative_max_iou", "must be in [0, 1)");
  require(hard_negative_rounds >= 0, "hard_negative_rounds", "must be non-negative");
  require(max_hard_negatives_per_frame >= 0, "max_hard_negatives_per_frame",
          "must be non-negative");
  require(std::isfinite(box_regression_ridge) && box_regression_ridge >= 0.0,
          "box_regression_ridge", "must be non-negative");
  require(box_regression_min_iou > 0.0 && box_regression_min_iou <= 1.0, "box_regression_min_iou",
          "must be in (0, 1]");
  require(std::isfinite(verifier_search.candidate_threshold), "verifier_search.candidate_threshold",
          "must be finite");
  require(std::isfinite(verifier_search.cascade_margin) && verifier_search.cascade_margin >= 0.0,
          "verifier_search.cascade_margin", "must be non-negative");
  require(verifier_components >= 1, "verifier_components", "must be at least 1");
  require(std::isfinite(verifier_gamma) && verifier_gamma > 0.0, "verifier_gamma",
          "must be positive");
  require(std::isfinite(verifier_c) && verifier_c > 0.0, "verifier_c", "must be positive");
}

DetectorTrainer::DetectorTrainer(const DetectorTrainerParams& params) : params_(params) {
  params_.validate();
}

TrainingResult DetectorTrainer::train(std::size_t frame_count, const TrainingFrameLoader& load,
                                      const TrainingProgressCallback& progress) const {
  using Stage = TrainingProgress::Stage;
  SampleSet samples(params_, progress);
  for (std::size_t i = 0; i < frame_count; ++i) {
    samples.collect(checked(load, i));
    samples.report(Stage::collecting, 0, i + 1, frame_count);
  }
  if (samples.positives() == 0 || samples.negatives() == 0)
    throw InvalidParams("DetectorTrainer: the frames gave " + std::to_string(samples.positives()) +
                        " positives and " + std::to_string(samples.negatives()) +
                        " negatives; training needs both");

  TrainingSummary summary;
  detail::LinearSvm svm = samples.fit(0);
  DetectorModel model(params_.detector.layout, svm.weights, svm.bias);
  for (int round = 1; round <= params_.hard_negative_rounds; ++round) {
    const auto detector = HogDepthDetector::create(every_height(params_.detector), model);
    std::size_t added = 0;
    for (std::size_t i = 0; i < frame_count; ++i) {
      added += samples.mine(*detector, checked(load, i));
      samples.report(Stage::mining, round, i + 1, frame_count);
    }
    summary.hard_negatives_per_round.push_back(added);
    if (added == 0) break;
    svm = samples.fit(round);
    model = DetectorModel(params_.detector.layout, svm.weights, svm.bias);
  }
  summary.frames = frame_count;
  summary.positives = samples.positives();
  summary.negatives = samples.negatives();
  summary.skipped_boxes = samples.skipped();
  summary.support_vectors = svm.support_vectors;
  summary.training_accuracy = samples.accuracy(model);
  TrainingResult fitted = fit_box_regression(model, frame_count, load, progress);
  summary.box_samples = fitted.summary.box_samples;
  summary.box_iou_before = fitted.summary.box_iou_before;
  summary.box_iou_after = fitted.summary.box_iou_after;
  if (params_.verifier) {
    TrainingResult verified = fit_verifier(fitted.model, frame_count, load, progress);
    summary.verifier_positives = verified.summary.verifier_positives;
    summary.verifier_negatives = verified.summary.verifier_negatives;
    summary.verifier_support_vectors = verified.summary.verifier_support_vectors;
    fitted.model = std::move(verified.model);
  }
  return {std::move(fitted.model), std::move(summary)};
}

TrainingResult DetectorTrainer::fit_verifier(const DetectorModel& model, std::size_t frame_count,
                                             const TrainingFrameLoader& load,
                                             const TrainingProgressCallback& progress) const {
  // The candidates as the detector with this verifier will see them: its search, the box
  // regression applied, before any verifier.
  HogDepthDetectorParams search = every_height(params_.detector);
  search.score_threshold = params_.verifier_search.candidate_threshold;
  search.cascade_margin = params_.verifier_search.cascade_margin;
  const DetectorModel linear(model.layout(), model.weights(), model.bias(), model.box_regression());
  const auto detector = HogDepthDetector::create(search, linear);
  VerifierSamples samples(model.layout(), params_.negative_max_iou);
  const auto report = [&](std::size_t frame) {
    if (progress)
      progress({TrainingProgress::Stage::verifier, 0, frame, frame_count, samples.positives(),
                samples.negatives()});
  };
  for (std::size_t i = 0; i < frame_count; ++i) {
    samples.collect(*detector, checked(load, i));
    report(i + 1);
  }
  TrainingResult out{linear, {}};
  out.summary.frames = frame_count;
  out.summary.verifier_positives = samples.positives();
  out.summary.verifier_negatives = samples.negatives();
  if (samples.positives() == 0 || samples.negatives() == 0) return out;
  out.model = DetectorModel(model.layout(), model.weights(), model.bias(), model.box_regression(),
                            samples.fit(params_));
  out.summary.verifier_support_vectors = out.model.verifier()->support_vectors();
  return out;
}

TrainingResult DetectorTrainer::fit_box_regression(const DetectorModel& model,
                                                   std::size_t frame_count,
                                                   const TrainingFrameLoader& load,
                                                   const TrainingProgressCallback& progress) const {
  TrainingResult out{model, {}};
  out.summary.frames = frame_count;
  if (params_.box_regression_ridge == 0.0) return out;
  const DetectorModel plain(model.layout(), model.weights(), model.bias());
  const auto detector = HogDepthDetector::create(every_height(params_.detector), plain);
  BoxSamples samples(model.layout());
  for (std::size_t i = 0; i < frame_count; ++i) {
    samples.collect(*detector, checked(load, i), params_.box_regression_min_iou);
    if (progress)
      progress({TrainingProgress::Stage::boxes, 0, i + 1, frame_count, samples.size(), 0});
  }
  if (samples.size() == 0) return out;
  BoxRegression regression = samples.fit(params_.box_regression_ridge);
  out.summary.box_samples = samples.size();
  out.summary.box_iou_before = samples.mean_iou({});
  out.summary.box_iou_after = samples.mean_iou(regression);
  out.model = DetectorModel(model.layout(), model.weights(), model.bias(), std::move(regression),
                            model.verifier());
  return out;
}

TrainingResult DetectorTrainer::train(const std::vector<TrainingFrame>& frames,
                                      const TrainingProgressCallback& progress) const {
  return train(
      frames.size(), [&frames](std::size_t i) { return frames[i]; }, progress);
}

}  // namespace orient
