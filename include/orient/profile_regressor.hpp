#pragma once
// The 000 document's own orientation regressor (sections 2.4-2.6 and 3.2), kept as the baseline
// the default regressor (orient/hog_regressor.hpp) is measured against: the three normalised
// depth profiles of ContourExtractor (orient/contours.hpp) fed to a linear libsvm model, either
//   svc12: the 12-class C-SVC of section 2.6 / Table 2 (linear, C = 1), one class per 30 degrees,
//          the estimate is the class's angle; or
//   svr:   the epsilon-SVR of section 3.2 / Table 4 (linear, C = 1, epsilon = 0.1) on the raw
//          angle in degrees. Nothing handles the wrap: -170 and 170 are 340 apart for it, so
//          people with their back to the camera come out near 0 or anywhere. That is the
//          document's method, measured as it is (docs/orientation-profiles.md).
// Neither uses the document's face cue (section 2.3), which is a separate stage.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "orient/contours.hpp"
#include "orient/orientation.hpp"

namespace orient {

struct ProfileRegressorParams {
  enum class Method {
    svc12,  ///< 12-class linear C-SVC, estimate = class angle (Table 2)
    svr,    ///< linear epsilon-SVR on alpha in degrees (Table 4)
  };

  /// The features. Stored in the model file: a loaded model always uses its own.
  ContourExtractorParams contours;
  Method method = Method::svc12;
  double c = 1.0;            ///< SVM cost C (Tables 2 and 4)
  double svr_epsilon = 0.1;  ///< svr: insensitive zone, degrees (Table 4)

  /// svc12's std_deg, degrees. Not measured on the training set, where the linear SVM is nearly
  /// always right: 15 is the half-width of a class. It is optimistic: on unseen subjects at
  /// continuous angles a third of the classes are wrong, many by 180 degrees, and the RMS error
  /// is ~70 degrees (docs/orientation-profiles.md). svr's std_deg is instead the RMS angular
  /// error on its own training samples (at least 1), measured by train() and stored in the model.
  double svc12_std_deg = 15.0;
  /// A box cut by the view (truncated_view, orientation.hpp, within 1 pixel) rests on a partial
  /// profile: std_deg is multiplied by this.
  double truncated_std_factor = 2.0;

  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// "svc12" or "svr".
std::string to_string(ProfileRegressorParams::Method method);

/// The 000 document's regressor (name "profile-svc12" or "profile-svr").
///
/// Model file (text, detail::ModelFileWriter): magic `orient-orientation-profile`, version 1,
/// header lines
///   method svc12|svr / c C / svr_epsilon E / std_deg S / truncated_std_factor F /
///   training_samples N
///   lines N, then N lines `line_height_rel h` / samples_per_line / min_line_pixels /
///   band_m front behind / value_unit_m / append_widths_m 0|1 /
///   torso_region l r t b / torso_centre_rel / front_quantile / background_margin_m /
///   body_half_m width depth / min_valid_pixels / feature_size N
/// then one section `libsvm`: libsvm's own model text (svm-predict can use it).
class ProfileRegressor : public OrientationRegressor {
 public:
  using Params = ProfileRegressorParams;

  /// Extracts the profiles of every box of frames 0 .. frame_count - 1 (boxes without profiles
  /// are skipped), then trains the SVM. Throws InvalidParams for invalid params, when fewer than
  /// 2 usable boxes were found or (svc12) all fall into one class; BadInput when a loaded frame
  /// is invalid or its boxes and orientations differ in number.
  static std::unique_ptr<ProfileRegressor> train(const ProfileRegressorParams& params,
                                                 std::size_t frame_count,
                                                 const OrientationFrameLoader& load,
                                                 const OrientationTrainingProgress& progress = {});

  /// Throws BadInput(path, reason) for a missing, unreadable, truncated or corrupt file, a wrong
  /// magic or version, invalid feature parameters, or a libsvm payload that is not a linear
  /// model of the file's method and feature size.
  static std::unique_ptr<ProfileRegressor> load(const std::string& path);
  /// Throws BadInput(path, reason) when the file cannot be written.
  virtual void save(const std::string& path) const = 0;

  /// The parameters in use (a loaded model's are its file's; svc12_std_deg as given).
  virtual const ProfileRegressorParams& params() const = 0;
  /// The std_deg of an estimate from a box inside the image.
  virtual double std_deg() const = 0;
  /// Training boxes whose profiles were used (stored in the model file).
  virtual std::size_t training_samples() const = 0;
};

}  // namespace orient
