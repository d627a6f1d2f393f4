#pragma once
// The default orientation regressor: RBF SVMs on HOG features of the person's normalised crop and
// a coarse range image, predicting the angle relative to the viewing ray
// (docs/orientation-regressor.md explains the choices and gives the measured figures).
//
// The 000 document's three depth profiles (section 2.4) with a linear SVM confuse front and back
// and under-fit; the whole crop's depth relief separates them. The crop is the box's
// normalise_depth_window (detector.hpp) on a fixed-aspect window as tall as the box, so the
// silhouette's width (narrow side-on, wide facing) stays in the image; its depths are converted to
// range (distance from the optical centre), see below. A person's appearance
// depends on their yaw relative to the ray through them, not relative to the optical axis, so the
// SVM learns r = wrap(alpha + bearing), where bearing = atan2(x, y) of the box's torso centre ray
// in G (+ = image right), and estimate() returns alpha = wrap(r - bearing): an off-axis person
// is not biased by the ray's angle. In depth along the optical axis a surface facing the ray
// tilts by the bearing; in range it does not, so the crop is sampled from range. By default
// (HogRegressorParams::virtual_camera) the crop is instead the box's virtual camera crop, which
// also removes the perspective stretch of an off-axis person.
//
// Learner: the features are standardised and projected onto their leading principal components,
// then two epsilon-SVRs (RBF kernel) predict sin r and cos r, r = atan2 of the two (no wrap at
// +-180 to learn), their support vectors merged into one dense matrix so that each kernel value is
// computed once. The length R = |(sin, cos)| measures how sure the SVRs are (both shrink towards
// 0 far from the training samples, and between two candidate angles): std_deg is a power law in
// R calibrated on held-out simulated subjects, widened for a box cut by the view.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "orient/detector.hpp"
#include "orient/orientation.hpp"

namespace orient {

struct HogRegressorParams {
  /// The crop's HOG layout and depth-to-image mapping (detector.hpp), smaller than the detector's
  /// 72x96: 40x56 pixels of 8-pixel cells, 864 HOG values (the orientation cue is the body's
  /// coarse relief), and twice the detector's depth gain, 300 levels per metre: the chest's and
  /// shoulders' relief, not the silhouette, separates nearby angles.
  HogDepthLayout layout = default_layout();
  /// The coarse range image: the crop averaged into coarse_cols x coarse_rows cells, each the mean
  /// valid range minus the crop's reference (torso) range, clamped to +-coarse_range_m; holes are
  /// left out, samples outside the image count as +coarse_range_m.
  int coarse_cols = 12;
  int coarse_rows = 12;
  double coarse_range_m = 0.4;
  /// The standardised features are projected onto this many principal components of the
  /// training set before the SVM: a small model file and cheap kernel values. 48 rather than 32
  /// once the training has four 2000-frame sets (docs/orientation-regressor.md, "Training").
  int components = 48;
  /// Where the crop comes from. false: the fixed-aspect window of the source image, in range, and
  /// the bearing of the torso centre's ray. true: the box's virtual camera crop
  /// (virtual_camera.hpp; layout.window_height_px square, edge-midpoint fit, margin 1.05, zero
  /// roll), in depth along the virtual axis, its central layout-sized window, and the bearing of
  /// the virtual axis: an off-axis person is seen without perspective stretching
  /// (docs/virtual-camera.md). Needs layout.window_width_px <= layout.window_height_px. A model
  /// file records it; load takes the file's value. true since the training has 8000 frames: then
  /// it beats range crops everywhere (docs/orientation-regressor.md, "Training").
  bool virtual_camera = true;

  // Training.
  /// Training samples at most (mirrored copies included), taken evenly from those collected:
  /// bounds the support vectors (nearly every sample becomes one), hence the model's size and
  /// the time per estimate. 40000 takes all of four 2000-frame `train` sets with their labelled
  /// and their detected boxes (train-orientation --detector).
  std::size_t max_samples = 40000;
  /// Each training crop is also used mirrored, with r -> -r.
  bool mirror = true;
  /// RBF kernel exp(-gamma |z - z'|^2) on the projected features: gamma = gamma_scale / raw
  /// feature count (11 / 1010 for the defaults; tuned on held-out simulated subjects).
  double gamma_scale = 11.0;
  /// 0: libsvm's epsilon-SVRs (svm_c, svr_epsilon), every support vector kept. N > 0: kernel ridge
  /// regression on a basis of N k-means centres of the training samples (a Nystroem
  /// approximation; ridge is its penalty): the model holds N vectors, whatever the sample count.
  std::size_t basis_size = 0;
  double ridge = 0.1;
  double svm_c = 4.0;         ///< SVR cost C (not binding at the defaults)
  double svr_epsilon = 0.05;  ///< SVR insensitive zone on sin and cos (0.05 ~ 3 degrees)

  // Prediction.
  /// Also predict on the crop's mirror image and average (sin, cos) with its mirrored answer
  /// (test-time augmentation; about 1.7x the time per estimate). A mirror that disagrees, as
  /// between front and back, shortens the averaged vector and so widens std_deg.
  bool mirror_average = true;

  // Uncertainty.
  /// std_deg = std_at_unit_length_deg x R^-std_length_exponent, at most 180 (R clamped to 1).
  /// 4 and 1.5 follow the RMS error per R bin on the static seed-21 and continuous seed-23 test
  /// sets: ~4-5 degrees for R > 0.6, ~13 at 0.45, 30-40 at 0.2-0.35, ~75 below 0.1.
  double std_at_unit_length_deg = 4.0;
  double std_length_exponent = 1.5;
  /// A box cut by the view (truncated_view, orientation.hpp, within border_margin_px): std_deg is
  /// multiplied by truncated_std_factor and at least truncated_min_std_deg (at most 180).
  double border_margin_px = 1.0;
  double truncated_std_factor = 3.0;
  double truncated_min_std_deg = 30.0;

  /// The default crop layout (see layout).
  static HogDepthLayout default_layout();
  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// The default OrientationRegressor (name "hog-svr").
///
/// Model file (detail::ModelFileWriter): magic `orient-orientation-hog`, version 2, a text
/// header with every feature parameter (layout, coarse grid, feature and component counts, the
/// target: `sin_cos_of_ray_relative_angle` for range crops,
/// `sin_cos_of_virtual_axis_relative_angle` for virtual camera crops, which is how a file records
/// HogRegressorParams::virtual_camera), the support vector count, the RBF gamma and the two SVRs'
/// rho (sine, cosine); then three binary sections, numbers little-endian binary32:
/// `projection` (per raw feature mean, then standard deviation, then the principal components row
/// by row), `support-vectors` (per component offset, then step, then one byte per component of
/// each support vector: value = offset + byte * step) and `coefficients` (per support vector its
/// sine and cosine SVR coefficient). Version 1 files (libsvm text) are refused: retrain.
class HogRegressor : public OrientationRegressor {
 public:
  using Params = HogRegressorParams;

  /// Trains on frames 0 .. frame_count - 1 of `load`, every box with its orientation (boxes with
  /// no valid depth are skipped). The uncertainty and prediction fields of `params` are kept in
  /// the regressor, not in its model file. Throws InvalidParams for invalid params or when fewer
  /// than 10 usable boxes were found, BadInput when a loaded frame is invalid or boxes and
  /// orientations differ in number.
  static std::unique_ptr<HogRegressor> train(const HogRegressorParams& params,
                                             std::size_t frame_count,
                                             const OrientationFrameLoader& load,
                                             const OrientationTrainingProgress& progress = {});

  /// Throws BadInput(path, reason) for a missing, unreadable, truncated or corrupt file, a wrong
  /// magic or version, an invalid or inconsistent feature layout or a section whose size or
  /// values do not fit the header. `runtime` supplies what the file does not store: the
  /// prediction and uncertainty fields (its feature fields are ignored, the file's are used; its
  /// training fields are kept as given).
  static std::unique_ptr<HogRegressor> load(const std::string& path,
                                            const HogRegressorParams& runtime = {});
  /// Throws BadInput(path, reason) when the file cannot be written.
  virtual void save(const std::string& path) const = 0;

  /// The parameters in use: the model's feature fields, the others as given to train or load.
  virtual const HogRegressorParams& params() const = 0;
  /// Support vectors of the merged dense matrix (what each estimate's cost scales with).
  virtual std::size_t support_vectors() const = 0;
  /// Length of the raw feature vector: HOG, coarse range cells, box width and height in metres
  /// (before the projection on `components` principal components).
  virtual std::size_t feature_count() const = 0;
};

}  // namespace orient
