#pragma once
// Training the HOG-on-depth detector (000 section 2.2: positives cropped from upper-body boxes,
// negatives from everything else, a linear C-SVC with C = 1, stored as libsvm's model), with rounds
// of hard-negative mining. Works from (depth frame, camera, ground-truth boxes) triples, so any
// data source (the simulator, a labelled dataset folder) can feed it.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/detector.hpp"

namespace orient {

/// One labelled frame.
struct TrainingFrame {
  DepthFrame frame;
  Camera camera;
  std::vector<Box> persons;  ///< ground-truth upper-body boxes; empty = nobody in the frame
  /// People who are neither positives nor negatives (mostly hidden behind somebody, out of
  /// range): no window overlapping them is taken as a negative.
  std::vector<Box> ignored;
};

/// Returns frame `index` (0 .. frame_count - 1). Called once per frame for collecting and once
/// per frame per mining round, in increasing order, so frames can be loaded or rendered on demand
/// instead of held in memory.
using TrainingFrameLoader = std::function<TrainingFrame(std::size_t index)>;

struct TrainingProgress {
  enum class Stage {
    collecting,  ///< cropping positives and negatives (round 0)
    training,    ///< the SVM solver is running
    mining,      ///< looking for hard negatives with the current model
    boxes,       ///< collecting the box regression's samples with the final model
    verifier,    ///< collecting the verifier's candidates (frames), then training it
  };
  Stage stage = Stage::collecting;
  int round = 0;              ///< 0 = the initial training, 1.. = mining rounds
  std::size_t frame = 0;      ///< frames done in this stage
  std::size_t frames = 0;     ///< frames in total
  std::size_t positives = 0;  ///< samples so far
  std::size_t negatives = 0;
};
using TrainingProgressCallback = std::function<void(const TrainingProgress&)>;

struct DetectorTrainerParams {
  /// Its layout becomes the model's; its search proposes negatives and, with its score
  /// threshold, mines hard ones, so train with the params the detector will run with.
  HogDepthDetectorParams detector;
  double svm_c = 1.0;     ///< C-SVC cost (the 000 document's Table 2)
  double svm_eps = 0.01;  ///< the solver's stopping tolerance (liblinear, dual)
  /// Positives: each ground-truth box is cropped as a detector window (the box's height, the
  /// window's aspect, centred on the box), plus jitter_copies copies shifted by N(0, shift) and
  /// scaled by U(1 - scale, 1 + scale), and the left-right mirror of each when `mirror`.
  int jitter_copies = 2;
  double jitter_shift_rel = 0.04;  ///< fraction of the box height
  double jitter_scale_rel = 0.05;
  bool mirror = true;
  /// Negatives of round 0 per frame: candidate windows of the detector's search and random
  /// person-sized windows at valid depths, none overlapping a ground-truth box by IoU above
  /// negative_max_iou.
  int proposal_negatives_per_frame = 8;
  int random_negatives_per_frame = 4;
  double negative_max_iou = 0.3;
  /// Hard-negative mining: after each training, windows the model scores at or above the
  /// detector's score_threshold that overlap no ground-truth box by IoU above negative_max_iou
  /// are added (the best-scoring first, at most max_hard_negatives_per_frame per frame) and the
  /// SVM is retrained; stops early when a round finds none.
  int hard_negative_rounds = 2;
  int max_hard_negatives_per_frame = 10;
  /// Box regression (BoxRegression): after the SVM, the detector runs on every frame and each
  /// detection overlapping a ground-truth box by IoU >= box_regression_min_iou (and its mirror)
  /// becomes a sample; ridge regression with penalty box_regression_ridge (on the weights, not
  /// the constants) fits the four corrections. 0 = no regression.
  double box_regression_ridge = 100.0;
  double box_regression_min_iou = 0.4;
  /// Verifier (DetectorVerifier): after the box regression, the detector runs on every frame
  /// with the linear stage searching as verifier_search says; each candidate overlapping a
  /// ground-truth box by IoU >= 0.5 is a positive, each overlapping no person (nor an ignored
  /// one) by more than negative_max_iou a negative. Their linear scores and HOG features train
  /// an RBF C-SVC (cost verifier_c, kernel exp(-verifier_gamma |u - v|^2)) on the score and
  /// verifier_components principal components. false = no verifier.
  bool verifier = true;
  DetectorVerifier::Search verifier_search;
  int verifier_components = 64;
  double verifier_gamma = 0.05;
  double verifier_c = 10.0;
  std::uint32_t seed = 1;  ///< jitter and random negatives; the same seed gives the same model

  /// Throws InvalidParams naming the field.
  void validate() const;
};

struct TrainingSummary {
  std::size_t frames = 0;
  std::size_t positives = 0;      ///< including jittered and mirrored copies
  std::size_t negatives = 0;      ///< including hard negatives
  std::size_t skipped_boxes = 0;  ///< ground-truth boxes without valid depth to normalise to
  std::vector<std::size_t> hard_negatives_per_round;
  int support_vectors = 0;         ///< training samples on or inside the last model's margin
  double training_accuracy = 0.0;  ///< share of training samples the final model gets right
  /// Box regression: detections it was fitted on (mirrors not counted) and their mean IoU with
  /// the ground truth before and after the correction (training frames).
  std::size_t box_samples = 0;
  double box_iou_before = 0.0;
  double box_iou_after = 0.0;
  /// Verifier: its candidates by label and its support vectors (0: none fitted).
  std::size_t verifier_positives = 0;
  std::size_t verifier_negatives = 0;
  std::size_t verifier_support_vectors = 0;
};

struct TrainingResult {
  DetectorModel model;
  TrainingSummary summary;
};

class DetectorTrainer {
 public:
  /// Throws InvalidParams naming the field.
  explicit DetectorTrainer(const DetectorTrainerParams& params = {});

  /// Trains on frames 0 .. frame_count - 1. Throws BadInput("training frame N", reason) for an
  /// invalid frame or one whose size is not its camera's, InvalidParams when there are no
  /// positives or no negatives. Memory: one feature vector (feature_size floats) per sample,
  /// and the solver's sparse copy while it trains; its time grows about linearly with the
  /// number of samples.
  TrainingResult train(std::size_t frame_count, const TrainingFrameLoader& load,
                       const TrainingProgressCallback& progress = {}) const;
  TrainingResult train(const std::vector<TrainingFrame>& frames,
                       const TrainingProgressCallback& progress = {}) const;

  /// `model` with a box regression fitted on frames 0 .. frame_count - 1 (its own regression,
  /// if any, is not used to find the samples), and summary.box_* filled in; the model is
  /// returned unchanged when box_regression_ridge is 0 or no detection matches. For a new
  /// labelling convention without retraining the SVM. Throws like train().
  TrainingResult fit_box_regression(const DetectorModel& model, std::size_t frame_count,
                                    const TrainingFrameLoader& load,
                                    const TrainingProgressCallback& progress = {}) const;

  /// `model` (its SVM and box regression kept) with a verifier fitted on frames 0 ..
  /// frame_count - 1 as `verifier` above says (whatever its value), and summary.frames and
  /// summary.verifier_* filled in; without a verifier (its own dropped, support vectors 0) when
  /// the candidates lack positives or negatives. Throws like train().
  TrainingResult fit_verifier(const DetectorModel& model, std::size_t frame_count,
                              const TrainingFrameLoader& load,
                              const TrainingProgressCallback& progress = {}) const;

  const DetectorTrainerParams& params() const { return params_; }

 private:
  DetectorTrainerParams params_;
};

}  // namespace orient
