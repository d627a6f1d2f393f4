#include "orient/detector_trainer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "orient/error.hpp"
#include "support/trained_detector.hpp"

namespace orient {
namespace {

TEST(DetectorTrainer, TrainsASeparatingModelAndReportsProgress) {
  const std::vector<TrainingFrame> frames = synth::training_frames(40, 10, 7);
  std::size_t collected = 0, trainings = 0, mined = 0, boxed = 0;
  TrainingProgress last;
  const auto t0 = std::chrono::steady_clock::now();
  const TrainingResult r =
      DetectorTrainer(synth::small_training_params()).train(frames, [&](const TrainingProgress& p) {
        collected += p.stage == TrainingProgress::Stage::collecting;
        trainings += p.stage == TrainingProgress::Stage::training;
        mined += p.stage == TrainingProgress::Stage::mining;
        boxed += p.stage == TrainingProgress::Stage::boxes;
        if (p.stage != TrainingProgress::Stage::boxes) last = p;
      });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("training_seconds", std::to_string(seconds));
  EXPECT_EQ(collected, frames.size());
  EXPECT_EQ(mined, r.summary.hard_negatives_per_round.size() * frames.size());
  EXPECT_EQ(trainings, 1 + (r.summary.hard_negatives_per_round.empty() ||
                                    r.summary.hard_negatives_per_round[0] == 0
                                ? 0u
                                : 1u));
  EXPECT_EQ(last.positives, r.summary.positives);
  EXPECT_EQ(boxed, frames.size());

  // 40 boxes x (1 + 2 jittered) x 2 mirrored.
  EXPECT_EQ(r.summary.positives + 6 * r.summary.skipped_boxes, 240u);
  EXPECT_GE(r.summary.negatives, 300u);
  EXPECT_GT(r.summary.support_vectors, 0);
  EXPECT_GE(r.summary.training_accuracy, 0.97);
  EXPECT_EQ(r.model.layout(), HogDepthLayout{});
}

TEST(DetectorTrainer, HardNegativeMiningAddsWhatTheModelGotWrong) {
  const std::vector<TrainingFrame> frames = synth::training_frames(20, 20, 3);
  DetectorTrainerParams p;
  p.verifier = false;  // the linear stage's own false alarms
  p.hard_negative_rounds = 0;
  p.proposal_negatives_per_frame = 1;  // a deliberately weak first model
  p.random_negatives_per_frame = 1;
  const TrainingResult weak = DetectorTrainer(p).train(frames);
  EXPECT_TRUE(weak.summary.hard_negatives_per_round.empty());

  // Count the weak model's false alarms on the training frames, then mine them.
  const auto weak_detector = HogDepthDetector::create(p.detector, weak.model);
  std::size_t false_alarms = 0;
  for (const TrainingFrame& f : frames)
    for (const Detection& d : weak_detector->score_windows(f.frame, f.camera)) {
      double best = 0.0;
      for (const Box& t : f.persons) best = std::max(best, iou(d.box, t));
      false_alarms += d.score >= 0.0 && best <= p.negative_max_iou;
    }
  ASSERT_GT(false_alarms, 0u) << "the weak model should make mistakes for this test to mean much";

  p.hard_negative_rounds = 2;
  const TrainingResult mined = DetectorTrainer(p).train(frames);
  ASSERT_FALSE(mined.summary.hard_negatives_per_round.empty());
  EXPECT_GT(mined.summary.hard_negatives_per_round[0], 0u);
  EXPECT_EQ(
      mined.summary.negatives, weak.summary.negatives + [&] {
        std::size_t n = 0;
        for (std::size_t h : mined.summary.hard_negatives_per_round) n += h;
        return n;
      }());
  const auto detector = HogDepthDetector::create(p.detector, mined.model);
  std::size_t remaining = 0;
  for (const TrainingFrame& f : frames)
    for (const Detection& d : detector->score_windows(f.frame, f.camera)) {
      double best = 0.0;
      for (const Box& t : f.persons) best = std::max(best, iou(d.box, t));
      remaining += d.score >= 0.0 && best <= p.negative_max_iou;
    }
  EXPECT_LT(remaining, false_alarms);
}

TEST(DetectorTrainer, TheBoxRegressionBringsBoxesCloserToTheTruth) {
  const std::vector<TrainingFrame> frames = synth::training_frames(60, 0, 11);
  DetectorTrainerParams p = synth::small_training_params();
  const TrainingResult r = DetectorTrainer(p).train(frames);
  ASSERT_FALSE(r.model.box_regression().empty());
  EXPECT_GE(r.summary.box_samples, 40u);
  EXPECT_GT(r.summary.box_iou_after, r.summary.box_iou_before + 0.02);

  // Unseen frames: the regressed boxes overlap the truth more than the plain ones.
  const std::vector<TrainingFrame> test = synth::training_frames(30, 0, 12);
  const auto with = HogDepthDetector::create(p.detector, r.model);
  const auto without = HogDepthDetector::create(
      p.detector, DetectorModel(r.model.layout(), r.model.weights(), r.model.bias()));
  double sum_with = 0.0, sum_without = 0.0;
  for (const TrainingFrame& f : test) {
    const auto best = [&](const HogDepthDetector& d) {
      double v = 0.0;
      for (const Detection& det : d.detect(f.frame, f.camera))
        for (const Box& t : f.persons) v = std::max(v, iou(det.box, t));
      return v;
    };
    sum_with += best(*with);
    sum_without += best(*without);
  }
  EXPECT_GT(sum_with, sum_without);

  // Refitting keeps the SVM; ridge 0 fits nothing.
  const TrainingResult refit = DetectorTrainer(p).fit_box_regression(
      r.model, frames.size(), [&](std::size_t i) { return frames[i]; });
  EXPECT_EQ(refit.model.weights(), r.model.weights());
  EXPECT_EQ(refit.model.box_regression().weights, r.model.box_regression().weights);
  p.box_regression_ridge = 0.0;
  EXPECT_TRUE(DetectorTrainer(p).train(frames).model.box_regression().empty());
}

TEST(DetectorTrainer, TheSameSeedGivesTheSameModel) {
  const std::vector<TrainingFrame> frames = synth::training_frames(12, 4, 5);
  DetectorTrainerParams p;
  p.hard_negative_rounds = 0;
  const TrainingResult a = DetectorTrainer(p).train(frames);
  const TrainingResult b = DetectorTrainer(p).train(frames);
  EXPECT_EQ(a.model.weights(), b.model.weights());
  EXPECT_EQ(a.model.bias(), b.model.bias());
  p.seed = 99;
  const TrainingResult c = DetectorTrainer(p).train(frames);
  EXPECT_NE(a.model.weights(), c.model.weights());
}

TEST(DetectorTrainer, LoadsFramesOnDemandThroughTheLoader) {
  const std::vector<TrainingFrame> frames = synth::training_frames(10, 2, 9);
  DetectorTrainerParams p;
  p.hard_negative_rounds = 1;
  std::vector<std::size_t> calls;
  const TrainingResult r = DetectorTrainer(p).train(frames.size(), [&](std::size_t i) {
    calls.push_back(i);
    return frames[i];
  });
  // Once for collecting, once per mining round that ran, once for the box regression and once
  // for the verifier, in order.
  const std::size_t passes = 3 + r.summary.hard_negatives_per_round.size();
  ASSERT_EQ(calls.size(), passes * frames.size());
  for (std::size_t k = 0; k < calls.size(); ++k) EXPECT_EQ(calls[k], k % frames.size());
}

TEST(DetectorTrainer, RejectsBadFramesAndDataWithoutBothClasses) {
  std::vector<TrainingFrame> frames = synth::training_frames(2, 0, 1);
  frames[1].frame.depth = cv::Mat(100, 100, CV_16UC1, cv::Scalar(1000));
  try {
    DetectorTrainer().train(frames);
    FAIL() << "a frame of the wrong size was accepted";
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), "training frame 1");
  }
  // Person-free frames only: no positives.
  EXPECT_THROW(DetectorTrainer().train(synth::training_frames(0, 3, 1)), InvalidParams);
}

TEST(DetectorTrainerParams, ValidateNamesTheField) {
  DetectorTrainerParams p;
  p.svm_c = 0.0;
  try {
    DetectorTrainer t(p);
    FAIL() << "C = 0 accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("svm_c"), std::string::npos);
  }
  p = DetectorTrainerParams{};
  p.negative_max_iou = 1.5;
  EXPECT_THROW(DetectorTrainer{p}, InvalidParams);
  p = DetectorTrainerParams{};
  p.detector.nms_iou = -1.0;
  EXPECT_THROW(DetectorTrainer{p}, InvalidParams);
  p = DetectorTrainerParams{};
  p.box_regression_ridge = -1.0;
  EXPECT_THROW(DetectorTrainer{p}, InvalidParams);
  p = DetectorTrainerParams{};
  p.verifier_gamma = 0.0;
  try {
    DetectorTrainer t(p);
    FAIL() << "gamma = 0 accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("verifier_gamma"), std::string::npos);
  }
  p = DetectorTrainerParams{};
  p.verifier_search.cascade_margin = -1.0;
  EXPECT_THROW(DetectorTrainer{p}, InvalidParams);
}

// The small set's candidates at a low threshold (-1.5, so that the empty rooms give some).
DetectorTrainerParams verifier_params() {
  DetectorTrainerParams p = synth::small_training_params();
  p.verifier = true;
  p.verifier_search.candidate_threshold = -1.5;
  p.verifier_components = 16;
  return p;
}

TEST(DetectorTrainer, TheVerifierLearnsFromTheRelaxedSearchsCandidates) {
  const std::vector<TrainingFrame> frames = synth::training_frames(40, 20, 7);
  const DetectorTrainerParams p = verifier_params();
  std::size_t verifier_reports = 0;
  const TrainingResult r = DetectorTrainer(p).train(frames, [&](const TrainingProgress& g) {
    verifier_reports += g.stage == TrainingProgress::Stage::verifier;
  });
  EXPECT_EQ(verifier_reports, frames.size());
  ASSERT_TRUE(r.model.verifier());
  EXPECT_GT(r.summary.verifier_positives, 30u);
  EXPECT_GT(r.summary.verifier_negatives, 0u);
  EXPECT_EQ(r.summary.verifier_support_vectors, r.model.verifier()->support_vectors());
  EXPECT_EQ(r.model.verifier()->components(), 16u);
  EXPECT_DOUBLE_EQ(r.model.verifier()->search().candidate_threshold, -1.5);

  // Unseen frames: with the verifier, fewer false alarms than the linear stage's candidates at
  // the same threshold, and nearly all of their people.
  const std::vector<TrainingFrame> test = synth::training_frames(30, 30, 8);
  HogDepthDetectorParams linear = p.detector;
  linear.use_verifier = false;
  linear.score_threshold = -1.5;
  linear.cascade_margin = p.verifier_search.cascade_margin;
  const auto candidates = HogDepthDetector::create(linear, r.model);
  const auto verified = HogDepthDetector::create(p.detector, r.model);
  const auto count = [&](const HogDepthDetector& d, std::size_t& hits, std::size_t& alarms) {
    for (const TrainingFrame& f : test)
      for (const Detection& det : d.detect(f.frame, f.camera)) {
        double best = 0.0;
        for (const Box& t : f.persons) best = std::max(best, iou(det.box, t));
        hits += best >= 0.5;
        alarms += best <= 0.3;
      }
  };
  std::size_t hits_c = 0, alarms_c = 0, hits_v = 0, alarms_v = 0;
  count(*candidates, hits_c, alarms_c);
  count(*verified, hits_v, alarms_v);
  ASSERT_GT(alarms_c, 0u) << "the candidates should hold false alarms for this test to mean much";
  EXPECT_LT(alarms_v, alarms_c);
  EXPECT_GE(hits_v, 0.9 * hits_c);

  // Refitting keeps the SVM and the box regression; a search that finds no candidates fits none.
  const auto load = [&](std::size_t i) { return frames[i]; };
  const TrainingResult refit = DetectorTrainer(p).fit_verifier(r.model, frames.size(), load);
  EXPECT_EQ(refit.model.weights(), r.model.weights());
  EXPECT_EQ(refit.model.box_regression().weights, r.model.box_regression().weights);
  EXPECT_EQ(refit.summary.verifier_support_vectors, r.summary.verifier_support_vectors);
  DetectorTrainerParams none = p;
  none.verifier_search.candidate_threshold = 50.0;
  const TrainingResult nothing = DetectorTrainer(none).fit_verifier(r.model, frames.size(), load);
  EXPECT_FALSE(nothing.model.verifier());
  EXPECT_EQ(nothing.summary.verifier_support_vectors, 0u);
  EXPECT_EQ(nothing.model.weights(), r.model.weights());
}

}  // namespace
}  // namespace orient
