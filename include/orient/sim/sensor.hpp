#pragma once
// Depth sensor models (stage SensorModel): turn the renderer's exact per-pixel depth into what a
// real depth camera reports -- noise, quantisation, shadow bands, holes, flying pixels, multipath.
// docs/sensors.md gives each model's physics, where every default below comes from, and how the
// kinect1 model compares with real Kinect v1 frames.
//
// Conventions: depth is z along the optical axis in metres (docs/formats.md), 0 = no reading.
// "Signal" is s = ir_albedo * cos_incidence / (z / 1 m)^2, the relative brightness of the sensor's
// own illumination returned by a surface (a white wall of albedo 0.6 seen head-on at 1 m has
// s = 0.6). The second centre of a triangulating sensor (Kinect v1 projector, right stereo imager)
// sits at +baseline_m along the camera's x axis (image right) when baseline_m > 0.

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

#include "orient/camera.hpp"
#include "orient/sim/rendered_frame.hpp"

namespace orient::sim {

enum class SensorKind {
  ideal,    ///< the true depth, untouched (tests, ground truth)
  kinect1,  ///< structured light (Kinect v1 / PrimeSense): disparity, projector shadows
  tof,      ///< continuous-wave time of flight (Kinect v2): flying pixels, multipath
  stereo,   ///< active stereo (RealSense D435): disparity, occlusion bands, left border band
};

/// "ideal", "kinect1", "tof" or "stereo". Throws orient::InvalidParams listing them otherwise.
SensorKind parse_sensor_kind(const std::string& name);
/// The name parse_sensor_kind() reads back to `kind`.
std::string to_string(SensorKind kind);

/// Everything a sensor model needs. A default-constructed SensorParams is the kinect1 preset;
/// fields a kind does not use hold that kind-independent default and are ignored (each field says
/// which models read it). Use the presets and change single fields.
struct SensorParams {
  SensorKind kind = SensorKind::kinect1;

  // ---- Range and image (every model) ----
  double min_range_m = 0.4;  ///< nearer = no reading
  /// Farther = no reading; may be +infinity. The kinect1 default is what OpenNI delivers (real
  /// frames hold readings to 6.5 m and more), not Microsoft's 4 m specification.
  double max_range_m = 8.0;
  double range_ramp_m = 1.5;  ///< readings drop out with a probability rising linearly from 0 at
                              ///< max_range_m - range_ramp_m to 1 at max_range_m; 0 = hard cut
  int border_left_px = 20;    ///< invalid margins of the output image (Kinect v1 depth registered
  int border_right_px = 47;   ///< to the colour camera by OpenNI has them; 0 for raw depth)
  int border_top_px = 35;
  int border_bottom_px = 2;

  // ---- Triangulation: kinect1 and stereo ----
  /// kinect1: IR camera to projector; stereo: left (output) to right imager. The other centre is
  /// at +baseline_m along x; a negative value mirrors the rig (shadows on the other side).
  double baseline_m = 0.075;
  /// kinect1 only: where the output camera sits along +x from the IR camera. 0 = raw IR depth;
  /// 0.025 = depth registered to the colour camera (between IR camera and projector), which moves
  /// part of the shadow band to the other side of objects.
  double registration_offset_m = 0.025;
  /// Focal length of the camera that measures the disparity, which the noise and the steps
  /// below are in pixels of: the Kinect v1's IR camera (~580 px at 640x480) when its depth is
  /// registered to the colour camera; 0 = the output camera's fx.
  double disparity_focal_px = 580.0;
  double disparity_noise_px = 0.05;  ///< std of the Gaussian disparity error before quantisation
  double disparity_step_px = 0.125;  ///< disparity quantisation (1/8 px Kinect v1, 1/32 px D400);
                                     ///< 0 = none
  double noise_corr_px = 1.0;        ///< correlation length (Gaussian sigma) of that error, pixels
  double lowfreq_noise_px = 0.02;    ///< std of a smooth disparity error field (systematic error)
  double lowfreq_cell_px = 80.0;     ///< its correlation length, pixels
  /// Correlation-window effect: a pixel within r px of a nearer surface takes that surface's
  /// disparity (foreground fattening, also into the shadow band beside it, which narrows by r),
  /// with r drawn per pixel around fatten_px with spread fatten_jitter_px (rough, blobby
  /// contours); fatten_px + 2 * fatten_jitter_px must not exceed 4. The same window averages the
  /// signal and incidence that decide dropouts, over 2 * ceil(fatten_px) + 1 pixels.
  double fatten_px = 1.3;
  double fatten_jitter_px = 0.8;
  /// A disparity step larger than this between neighbours is a depth edge whose pixels may be
  /// lost (edge_hole_prob); the window matches smaller ones (an arm in front of the chest).
  double edge_disparity_px = 2.0;

  // ---- Time of flight: tof ----
  /// Depth noise std at the reference signal: sigma(z) = tof_sigma0_m + tof_sigma1_m * z +
  /// tof_sigma2_m * z^2 (z in metres); it grows as sqrt(tof_reference_signal / (albedo * cos)).
  double tof_sigma0_m = 0.0015;
  double tof_sigma1_m = -0.0005;
  double tof_sigma2_m = 0.0003;
  double tof_reference_signal = 0.6;  ///< albedo * cos at which sigma(z) was measured
  double flying_pixel_prob = 0.6;     ///< share of edge pixels whose depth mixes both surfaces
  double multipath_gain = 1.0;        ///< scale of the one-bounce multipath estimate; 0 = off
  double multipath_max_m = 0.04;      ///< cap on the multipath depth excess

  // ---- Dropouts (kinect1, tof, stereo) ----
  double signal_low = 0.004;       ///< signal below this: always lost (dark or far surfaces)
  double signal_high = 0.015;      ///< signal above this: never lost for want of signal
  double grazing_cos_low = 0.08;   ///< |cos incidence| below this: always lost
  double grazing_cos_high = 0.25;  ///< above this: never lost for the angle
  double edge_hole_prob = 0.2;     ///< loss probability of a pixel next to a depth edge
  double blob_px = 3.0;            ///< correlation length of the loss pattern (hole size) and
                                   ///< of the contour roughness, pixels; 0 = pixel by pixel
  double edge_jump_rel = 0.05;     ///< neighbours whose depths differ by more than this fraction
                                   ///< of the farther one are on two sides of a depth edge (for
                                   ///< shadows and, in tof, flying pixels and edge holes)

  static SensorParams ideal();    ///< exact depth (NaN becomes 0), no range cut, no margins
  static SensorParams kinect1();  ///< Kinect v1 via OpenNI, depth registered to colour
  static SensorParams tof();      ///< Kinect v2 via libfreenect2 defaults
  static SensorParams stereo();   ///< RealSense D435 at the default preset

  /// Throws orient::InvalidParams naming the first bad field.
  void validate() const;
};

/// A depth camera's measurement process. Implementations are thread-safe: apply() may be called
/// concurrently from several threads. A model keeps its scratch images (about 15 MB at 640x480)
/// from one call to the next, since allocating them per frame costs more than the model itself;
/// a call that finds them in use by another thread works in its own.
class SensorModel {
 public:
  using Params = SensorParams;
  virtual ~SensorModel() = default;
  SensorModel(const SensorModel&) = delete;
  SensorModel& operator=(const SensorModel&) = delete;

  /// Validates `params` (throws InvalidParams) and returns the model of params.kind.
  static std::unique_ptr<SensorModel> create(const SensorParams& params);

  /// The depth image the sensor reports for the rendered frame `in` seen through `cam`:
  /// CV_32FC1 of cam's size, metres along the optical axis, 0 = no reading. The same (in, cam,
  /// seed) always gives the same image; different seeds give independent noise.
  /// Reads in.depth_m, and in.ir_albedo and in.cos_incidence for every kind but ideal; `in` is
  /// not modified and the result shares no memory with it. Throws orient::InvalidParams when cam
  /// is invalid and orient::BadInput when a needed image is missing, is not CV_32FC1 or does not
  /// have cam's size.
  virtual cv::Mat apply(const RenderedFrame& in, const PinholeCamera& cam,
                        std::uint64_t seed) const = 0;

  const SensorParams& params() const { return params_; }

 protected:
  explicit SensorModel(const SensorParams& params) : params_(params) {}

 private:
  SensorParams params_;
};

}  // namespace orient::sim
