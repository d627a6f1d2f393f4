#pragma once
// The contour extractor stage (000 sections 2.4-2.5): horizontal depth profiles across a person's
// upper-body box, normalised into one feature vector for an orientation regressor.
//
// Each line is one image row of the box at a fixed fraction of the box's height, measured from
// the box's TOP edge (the head top): the 000 document's 0.45 h (upper chest), 0.75 h (upper
// abdomen) and 0.95 h (lower abdomen, just above the hips), section 2.4. Along a line only the
// person's own pixels count: valid depths whose forward distance lies in a band around the
// person's torso surface (torso_surface_depth_m, orient/position.hpp), so holes, the background
// behind the person and anything well in front are left out. A line's profile runs from its
// leftmost to its rightmost person pixel; columns without a person pixel in between (holes, the
// gap between arm and torso) are filled by linear interpolation of their neighbours.
//
// Normalisation (section 2.5): every value is the surface's forward distance minus the nearest
// point of the body (the minimum over all lines), squared, then each line is resampled to a
// fixed number of samples by linear interpolation (Eq. 4), and the lines are concatenated.
// "Forward distance" is the surface point's coordinate along the ground frame G's y axis (the
// camera's horizontal forward direction, docs/formats.md); for a level camera it is the depth
// itself, as in the document, and a pitched camera does not tilt the profiles.

#include <memory>
#include <optional>
#include <vector>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/position.hpp"

namespace orient {

struct ContourExtractorParams {
  /// Rows of the lines, as fractions of the box height from its top edge, each in [0, 1); any
  /// number of lines (at least one), in any order (the features follow this order). The 000
  /// document's upper chest, upper abdomen and lower abdomen.
  std::vector<double> line_heights_rel = {0.45, 0.75, 0.95};
  /// Samples per line after the resampling of Eq. 4 (the document does not give its width).
  int samples_per_line = 32;
  /// A line with fewer person pixels than this gives no features (the person is cut or hidden
  /// there): extract() is empty.
  int min_line_pixels = 6;
  /// The person's pixels: forward distance within [surface - band_front_m, surface +
  /// band_behind_m] of the torso's front surface, metres. In front: forearms and hands held
  /// forward; behind: a side-on body (shoulder to shoulder ~0.45 m) and the arms beside it,
  /// while a wall or another person farther back is excluded.
  double band_front_m = 0.3;
  double band_behind_m = 0.5;
  /// Unit of the profile values before squaring, metres (0.1: decimetres, so a 20 cm relief
  /// gives 4). The document squares Kinect depths without saying the unit; the unit sets the
  /// scale the SVM's C = 1 acts on. With 0.1 the 12-class SVM is as accurate as with 0.001 or
  /// 0.01 and the SVR converges in a fraction of a second (with 0.01 libsvm stops at its
  /// iteration limit after ~10 s); 1 (metres) regularises the SVM into ~40 % accuracy.
  double value_unit_m = 0.1;
  /// Also append each line's metric width (first to last person pixel, metres) after the
  /// profiles: a side-on body is narrower than a frontal one, which the resampling hides.
  bool append_widths_m = false;
  /// How the torso's front surface (the band's anchor) is measured inside the box.
  PositionParams position;

  /// Throws InvalidParams naming the field.
  void validate() const;
  /// line count x samples_per_line, plus the line count when append_widths_m.
  int feature_size() const;
};

/// Turns a person's box into the normalised, concatenated depth profiles above.
class ContourExtractor {
 public:
  using Params = ContourExtractorParams;

  /// Throws InvalidParams naming the field.
  static std::unique_ptr<ContourExtractor> create(const ContourExtractorParams& params);
  virtual ~ContourExtractor() = default;
  ContourExtractor(const ContourExtractor&) = delete;
  ContourExtractor& operator=(const ContourExtractor&) = delete;

  /// feature_size() values: each line's samples_per_line profile values (left to right in the
  /// image, units value_unit_m squared, >= 0, 0 at the body's nearest point), in
  /// line_heights_rel order, then the widths in metres when asked. `box` may reach beyond the
  /// image (only its pixels inside count). Empty when the torso's surface cannot be measured or
  /// a line lies outside the image or holds fewer than min_line_pixels person pixels. Throws
  /// BadInput for an invalid frame (DepthFrame::validate) or one whose size is not the
  /// camera's. Const and keeps nothing between calls.
  virtual std::optional<std::vector<float>> extract(const DepthFrame& frame, const Camera& camera,
                                                    const Box& box) const = 0;

  virtual int feature_size() const = 0;
  virtual const ContourExtractorParams& params() const = 0;

 protected:
  ContourExtractor() = default;
};

}  // namespace orient
