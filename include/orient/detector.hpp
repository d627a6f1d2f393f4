#pragma once
// The upper-body detector (000 section 2.2): HOG features of depth windows scored by a linear SVM.
//
// A window of the depth frame is mapped to an 8-bit image relative to its own reference depth
// (normalise_depth_window), so the silhouette and the body relief drive the gradients, not the
// absolute distance. HOG features of that image (72x96 window, 8x8 cells, 16x16 blocks, 9 bins)
// are scored as w.x + b, the collapsed form of a libsvm linear C-SVC. The default search takes
// its windows from depth: a person's metric size fixes the window's pixel size at each distance,
// so only a few windows per person-like blob are scored (propose_windows). A blind multi-scale
// sliding window search is kept for comparison. docs/detector.md explains the choices.

#include <array>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/position.hpp"

namespace orient {

/// One detected person.
struct Detection {
  Box box;  ///< the upper-body box (docs/formats.md), pixels
  /// SVM decision value w.x + b, or the verifier's when one judged the detection; > 0 leans
  /// "person", larger = more certain.
  double score = 0.0;
  /// Distance of the person's nearest torso surface along the optical axis, metres
  /// (torso_surface_depth_m of the box, leaving out what lies in front of the person, see
  /// HogDepthDetectorParams::occluder_depth_ratio; the window's reference depth if empty).
  double depth_m = 0.0;
  /// The HOG window that scored (pixels, the layout's aspect; it may reach beyond the image).
  Box window;
};

/// A stage that finds people's upper bodies in a depth frame.
class Detector {
 public:
  virtual ~Detector() = default;
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  /// The people in `frame`, best score first; empty when nobody is found (an all-zero frame
  /// included). Throws BadInput when the frame is invalid (DepthFrame::validate) or its size is
  /// not the camera's. Const, and keeps nothing between calls: one detector may serve several
  /// threads.
  virtual std::vector<Detection> detect(const DepthFrame& frame, const Camera& camera) const = 0;

 protected:
  Detector() = default;
};

/// What a model and the detector must agree on: the HOG layout and the depth-to-image mapping.
/// Stored in the model file and checked when a model is used.
struct HogDepthLayout {
  int window_width_px = 72;   ///< HOG window (the 000 document's 72x96)
  int window_height_px = 96;  ///< HOG window height
  int cell_px = 8;            ///< HOG cell side
  int block_px = 16;          ///< HOG block side (2x2 cells)
  int block_stride_px = 8;    ///< HOG block stride
  int bins = 9;               ///< orientation bins over 0-180 degrees (unsigned gradients)
  /// 8-bit grey levels per metre of depth difference from the window's reference depth:
  /// v = 128 + gain (z_ref - d). 150 puts the 0.5 m background step at 75 levels and the
  /// body's relief (~0.1-0.2 m) at 15-30 levels.
  double depth_gain_per_m = 150.0;
  /// Depths beyond z_ref + this margin are background and flattened to one value, metres.
  double background_margin_m = 0.5;
  /// The window's central region whose median valid depth is z_ref, as fractions of the
  /// window's width (left, right) and height (top, bottom): the chest of an upper-body window.
  double reference_left_rel = 0.3;
  double reference_right_rel = 0.7;
  double reference_top_rel = 0.25;
  double reference_bottom_rel = 0.75;
  /// Depths nearer than z_ref - this margin are something in front of the person (somebody
  /// nearer, a chair back) and take the background value, as samples outside the image do: the
  /// window shows the outline of what is seen of the person, not the occluder's edge across it.
  /// The default lies beyond arm's reach in front of the chest. 0 = off (models saved before
  /// it, whose files lack the line, load as 0), metres.
  double occluder_margin_m = 0.5;

  /// Length of the HOG feature vector: blocks across x blocks down x cells per block x bins
  /// (3168 for the defaults).
  int feature_size() const;
  /// Throws InvalidParams naming the field (sizes that cv::HOGDescriptor rejects, non-positive
  /// gain or margin, an empty or out-of-range reference region).
  void validate() const;
  bool operator==(const HogDepthLayout& o) const;
  bool operator!=(const HogDepthLayout& o) const { return !(*this == o); }
};

/// One depth window as HOG sees it.
struct DepthWindow {
  cv::Mat image;                   ///< CV_8UC1, window_height_px x window_width_px
  double reference_depth_m = 0.0;  ///< z_ref: median valid depth of the central region, metres
};

/// Samples `window` (pixels; it may extend beyond the image) of `frame` onto the layout's
/// window grid (nearest pixel) and maps each depth d to v = clamp(128 + gain (z_ref - d), 0, 255).
/// Depths beyond z_ref + background_margin_m or nearer than z_ref - occluder_margin_m (when on),
/// and samples outside the image or outside what the sensor sees (sensor_region,
/// depth_frame.hpp), take the background value clamp(128 - gain margin). Holes (0) take the value
/// of the nearest non-hole sample in the same row (the background value when the row has none).
/// Adding a constant to every depth leaves the image unchanged. Empty when the central region has
/// no valid depth (nothing to normalise to). Throws BadInput for an invalid frame, InvalidParams
/// for an invalid layout.
std::optional<DepthWindow> normalise_depth_window(const DepthFrame& frame, const Box& window,
                                                  const HogDepthLayout& layout);

/// The HOG features (layout.feature_size() values, cv::HOGDescriptor's block order) of a
/// normalised window image. Throws InvalidParams when the image is not CV_8UC1 of the layout's
/// window size.
std::vector<float> hog_features(const cv::Mat& window_8u, const HogDepthLayout& layout);

/// Bounding-box regression (Girshick et al., "Rich feature hierarchies...", CVPR 2014,
/// appendix C): four linear functions of a window's HOG features that move a detection's box
/// toward the labelled upper-body box. For a box (x, y, w, h) they predict
/// dx = (cx' - cx) / w, dy = (y' - y) / h, dw = log(w' / w), dh = log(h' / h), each clamped to
/// +-max_correction so that an odd window cannot throw the box far away.
struct BoxRegression {
  /// 4 rows (dx, dy, dw, dh) of feature_size + 1 values, row-major; each row's last is its
  /// constant. Empty = no regression (the box is left as it is).
  std::vector<double> weights;
  static constexpr double max_correction = 0.3;

  bool empty() const { return weights.empty(); }
  /// The corrected box. Throws InvalidParams when features.size() + 1 is not a row's length.
  Box apply(const std::vector<float>& features, const Box& box) const;
  /// The four targets that would move `from` onto `to` (unclamped).
  static std::array<double, 4> targets(const Box& from, const Box& to);
};

namespace detail {
struct VerifierData;
}

/// The detector's optional second stage: an RBF C-SVC (libsvm) on a window's linear score and
/// the leading principal components of its HOG features. The linear SVM alone must be strict to
/// keep stacked-leaf plants and carried bags out, and then misses people seen in part; with a
/// verifier the linear stage passes more candidates (a lower threshold, every height of a blob)
/// and the verifier, trained on such candidates, decides (docs/detector.md, "Verifier").
/// Immutable; copies share their data.
class DetectorVerifier {
 public:
  /// The candidate search the verifier was trained on and judges: windows scoring at least
  /// candidate_threshold are candidates, and a blob's other windows are scored when its first
  /// one scores at least candidate_threshold - cascade_margin.
  struct Search {
    double candidate_threshold = -0.6;
    double cascade_margin = 2.0;
  };

  explicit DetectorVerifier(std::shared_ptr<const detail::VerifierData> data);

  /// The decision value for a candidate with these HOG features and linear score: > 0 leans
  /// "person". Throws InvalidParams when features.size() is not the layout's feature size.
  double decision(const std::vector<float>& features, double score) const;

  const Search& search() const;
  std::size_t components() const;       ///< principal components of the HOG features
  std::size_t support_vectors() const;  ///< of the RBF C-SVC
  /// The library's own view (the model file, the trainer).
  const detail::VerifierData& data() const { return *data_; }

 private:
  std::shared_ptr<const detail::VerifierData> data_;
};

/// A trained linear classifier over a layout's HOG features: score = w.x + b, with an optional
/// BoxRegression over the same features and an optional DetectorVerifier.
///
/// File format (text): a header the loader checks, then libsvm's own model text.
///   orient-detector                  magic
///   version 2                        format version
///   window 72 96 / cell 8 / block 16 / stride 8 / bins 9
///   depth_gain_per_m .. / background_margin_m .. / reference_region l r t b
///   occluder_margin_m ..             only when it is on (absent: 0)
///   verifier t m K S gamma rho       only with a verifier: its Search (t, m), K components,
///                                    S support vectors, the RBF's gamma and libsvm's rho
///   payload_bytes N / payload_fnv1a64 H   size and checksum of what follows
///   libsvm                           then exactly N bytes written by libsvm's svm_save_model
///   payload_bytes N / payload_fnv1a64 H / box_regression   then the regression's weights as
///                                    text, 4 lines of feature_size + 1 numbers (empty: none)
///   ... / verifier_projection        with a verifier: binary32 (little-endian) mean and scale
///                                    per feature, then K rows of feature_size
///   ... / verifier_svm               S rows of binary32: coefficient, then K + 1 values (the
///                                    linear score, then the components)
/// The payload is a two-class linear C-SVC model (svm-predict can use it). save() writes the
/// collapsed form, one support vector w with coefficient 1 and rho = -b; load() also accepts a
/// payload with many support vectors and collapses it.
class DetectorModel {
 public:
  /// Throws InvalidParams when the layout is invalid, weights.size() != layout.feature_size(),
  /// or a value is not finite, or box_regression is neither empty nor 4 x (feature size + 1)
  /// finite values. Weights are rounded to the 8 significant digits libsvm's file stores, so
  /// that a saved and re-loaded model scores identically.
  DetectorModel(const HogDepthLayout& layout, std::vector<double> weights, double bias,
                BoxRegression box_regression = {},
                std::optional<DetectorVerifier> verifier = std::nullopt);

  /// Throws BadInput(path, reason) for a missing, unreadable, corrupt (checksum), truncated,
  /// wrong-magic or wrong-version file, or a payload libsvm cannot read or that is not a linear
  /// two-class C-SVC of the layout's feature size.
  static DetectorModel load(const std::string& path);
  /// Throws BadInput(path, reason) when the file cannot be written.
  void save(const std::string& path) const;

  /// w.x + b. Throws InvalidParams when features.size() != feature size.
  double score(const std::vector<float>& features) const;

  const HogDepthLayout& layout() const { return layout_; }
  const std::vector<double>& weights() const { return weights_; }
  double bias() const { return bias_; }
  const BoxRegression& box_regression() const { return box_regression_; }
  const std::optional<DetectorVerifier>& verifier() const { return verifier_; }

 private:
  HogDepthLayout layout_;
  std::vector<double> weights_;
  double bias_;
  BoxRegression box_regression_;
  std::optional<DetectorVerifier> verifier_;
};

/// Where the detector looks.
enum class SearchMode {
  depth_guided,  ///< windows from person-sized blobs of the depth frame (fast, the default)
  multiscale,    ///< every window of a scale pyramid (step scale_step), blind to depth
};

struct HogDepthDetectorParams {
  /// Must equal the model's layout (create() checks).
  HogDepthLayout layout;
  SearchMode search = SearchMode::depth_guided;

  /// The upper body's metric height (head top to hips), metres: windows are sized from it,
  /// window width = height x window_width_px / window_height_px (0.56-0.71 m for the defaults,
  /// covering a 0.55-0.65 m wide upper body and some margin).
  double min_body_height_m = 0.75;
  double max_body_height_m = 0.95;
  /// Window heights tried per blob, evenly spaced over [min, max].
  int body_height_steps = 3;
  /// People are looked for at depths (along the optical axis) in this range, metres.
  double min_range_m = 0.5;
  double max_range_m = 6.0;
  /// Windows scoring below this are not people (SVM decision value). With a verifier in use, the
  /// verifier's Search takes its place (and the cascade margin's).
  double score_threshold = 0.0;
  /// With a model that has a verifier: true runs it, keeping the candidates whose decision value
  /// is at least verifier_threshold (their score is then the verifier's decision value); false
  /// runs the linear stage alone, as for a model without one.
  bool use_verifier = true;
  double verifier_threshold = 0.0;
  /// Non-maximum suppression: a window overlapping a better one by IoU above this is dropped.
  double nms_iou = 0.4;
  /// Reported boxes are narrowed to the person's silhouette in the shoulder and upper-arm band
  /// (the window is wider than a side-on person); false reports the whole window.
  bool refine_width = true;

  // Depth-guided search.
  int max_candidates = 24;  ///< windows proposed per frame at most, nearest blobs first
  /// Per blob the middle-height window is scored first and the blob's other windows only when
  /// it scores at least score_threshold - cascade_margin (HOG is most of the cost; a wall
  /// corner or a pole is rejected with one window). A large value scores every window.
  double cascade_margin = 1.0;
  /// True: after the middle height, the others are scored as a climb, toward smaller bodies
  /// while the score rises, toward larger ones only when the first smaller one scored lower; a
  /// fifth fewer windows on multi-person frames at the same detection figures, but the shipped
  /// orientation model, trained on the full search's boxes, flips more often behind it
  /// (docs/detector.md, step 5). False scores every height (and the trainer's mining always does).
  bool climb_scales = false;
  int grid_step_px = 4;  ///< the depth frame is sampled every grid_step_px pixels
  double cell_m = 0.1;   ///< floor-plane occupancy grid cell (G x-y), metres
  /// Samples whose height above the floor (G z) is in this range belong to torsos and heads.
  double min_point_height_m = 0.8;
  double max_point_height_m = 2.0;
  /// A blob whose highest sample is below this is not a standing person (unless it reaches the
  /// top of the image), metres.
  double min_top_height_m = 1.2;
  /// Head top assumed when a blob reaches the top of the image (the head is cut), metres.
  double cut_head_top_m = 1.75;
  int min_blob_points = 20;  ///< samples a blob needs
  /// Blobs wider than this along their longer floor axis (walls, groups) are split at the peaks
  /// of their height profile (heads); a blob without a peak is dropped, metres.
  double max_single_blob_extent_m = 0.8;
  double peak_prominence_m = 0.1;     ///< a head rises this much above the shoulders beside it
  double person_half_width_m = 0.35;  ///< half-width of the slice of a split blob around a peak
  /// People close together (one half behind another, a group) make one blob of the floor grid,
  /// whose windows sit between them. True: a blob with two or more head tops also proposes, per
  /// head, the cells within person_half_width_m of it and nearer to it than to another head. A
  /// head top is the blob's highest cell within head_radius_m, below max_point_height_m (a cell
  /// reaching it is a wall or tall furniture), with a cell peak_prominence_m lower on both sides
  /// across the line of sight within person_half_width_m (shoulders, or a side-on body).
  bool split_at_heads = true;
  double head_radius_m = 0.25;

  // Multi-scale search.
  double scale_step = 1.1;          ///< window size ratio between pyramid levels
  int multiscale_stride_cells = 1;  ///< window stride, in HOG cells of the window grid
  /// Skip windows whose metric height at their reference depth (pixels x z_ref / fy) is outside
  /// [min_body_height_m / 1.25, max_body_height_m x 1.25] before HOG; false = fully blind.
  bool multiscale_check_size = true;

  /// How a detection's depth_m is measured inside its box.
  PositionParams position;
  /// A window's height fixes how near its person can be: fy x min_body_height_m / height.
  /// Depths nearer than this fraction of that are something in front of the person (another
  /// person hiding part of them) and do not count for depth_m; 0 counts every depth.
  double occluder_depth_ratio = 0.75;

  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// The candidate windows the detector scores for this frame and camera (fixed aspect, pixels,
/// possibly reaching beyond the image when a person is cut by its border). Empty for an
/// all-zero frame. Throws BadInput like Detector::detect, InvalidParams for invalid params.
std::vector<Box> propose_windows(const DepthFrame& frame, const Camera& camera,
                                 const HogDepthDetectorParams& params);

/// Greedy non-maximum suppression: detections sorted by score (best first), each dropped when
/// its IoU with an already kept one exceeds iou_threshold.
std::vector<Detection> non_max_suppression(std::vector<Detection> detections, double iou_threshold);

/// HOG on depth with a linear SVM (000 section 2.2), depth-guided or multi-scale search.
class HogDepthDetector : public Detector {
 public:
  using Params = HogDepthDetectorParams;

  /// Throws InvalidParams naming the field when params are invalid or params.layout differs
  /// from the model's layout.
  static std::unique_ptr<HogDepthDetector> create(const HogDepthDetectorParams& params,
                                                  DetectorModel model);

  /// Every window the search scores (not a blob's others once the cascade rejects it), with
  /// its score, unthresholded, before NMS, width refinement and box regression (box = the
  /// window; depth_m = the window's reference depth). For training and diagnostics.
  virtual std::vector<Detection> score_windows(const DepthFrame& frame,
                                               const Camera& camera) const = 0;

  virtual const HogDepthDetectorParams& params() const = 0;
  virtual const DetectorModel& model() const = 0;
};

}  // namespace orient
