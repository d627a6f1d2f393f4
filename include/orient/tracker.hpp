#pragma once
// The box tracker (000 section 2.2, Eq. 3, and section 3.1): one constant-velocity Kalman filter
// per person over the upper-body box and the person's distance, detections assigned to tracks
// with the Hungarian algorithm, tracks kept alive (predicted) through missed detections, and the
// target = the largest (nearest) confirmed box.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/detector.hpp"
#include "orient/position.hpp"

namespace orient {

/// Minimum-cost assignment of rows to columns (Hungarian / Kuhn-Munkres with potentials,
/// O(n^2 m) for n = min(rows, cols)). Entries may be +infinity: a forbidden pair. Returns, for
/// each row, its column or -1. Among assignments with the most allowed pairs, the total cost is
/// the smallest. Any shape, including empty and rectangular. Throws InvalidParams for NaN or
/// -infinity entries.
std::vector<int> solve_assignment(const Eigen::MatrixXd& cost);

/// The filter's state is exactly Eq. 3's: [x_c, y_c, d_c, w, h, vx, vy, vd] (box centre and size
/// in pixels, distance d_c in metres, their rates per second); x_c, y_c, d_c move with constant
/// velocity, w and h are random walks.
struct BoxTrackerParams {
  /// Eq. 3's process noises epsilon enter Q as variances added per frame at the reference rate
  /// below: px^2 for the centre, width and height, m^2 for the distance. A frame interval dt
  /// adds dt * noise_reference_fps times as much (a random walk's variance grows with time), so
  /// the filter behaves alike at any frame rate.
  double centre_noise = 0.1;     ///< epsilon_xc = epsilon_yc, px^2 per frame
  double size_noise = 0.1;       ///< epsilon_w = epsilon_h, px^2 per frame
  double distance_noise = 0.01;  ///< epsilon_dc, m^2 per frame
  /// Eq. 3 gives no value for the rates' noise; walking people start, stop and turn, so the
  /// centre's rate takes ~(7 px/s)^2 per frame and the distance's ~(0.05 m/s)^2.
  double centre_velocity_noise = 50.0;      ///< epsilon_vx = epsilon_vy, (px/s)^2 per frame
  double distance_velocity_noise = 0.0025;  ///< epsilon_vd, (m/s)^2 per frame
  double noise_reference_fps = 30.0;        ///< the Kinect's rate the epsilons are per frame of

  /// Measurement noise R (standard deviations): the box's centre and size relative to its
  /// height (detector boxes jitter in proportion to their size), the distance in metres.
  double centre_measurement_std_rel = 0.04;
  double size_measurement_std_rel = 0.06;
  double distance_measurement_std_m = 0.05;
  /// A new track's rate uncertainty (standard deviations).
  double initial_velocity_std_px_s = 150.0;
  double initial_distance_velocity_std_mps = 1.0;

  /// A detection may update a track only when its squared Mahalanobis distance from the
  /// track's predicted measurement (5 degrees of freedom) is at most this (chi-square 99.9 %).
  double gate_mahalanobis2 = 20.5;
  /// Cost of an assignment = squared Mahalanobis distance + this x (1 - IoU), so that between
  /// near-equal distances the better-overlapping pair wins.
  double iou_cost_weight = 1.0;
  /// A track is confirmed after this many detections (a tentative track that misses once is
  /// dropped).
  int min_hits = 3;
  /// In the tracker's first min_hits updates (since creation or reset()) no history can show
  /// min_hits detections yet: a track started then is confirmed at once, as in SORT (Bewley et
  /// al., ICIP 2016), so that the people in view from the first frame are reported from it. It
  /// is still dropped if it misses before its min_hits-th detection.
  bool confirm_at_start = true;
  /// A confirmed track is predicted through missed detections and dropped when none has come
  /// for longer than this, seconds (the 000 document's Fig. 14: the tracker holds the person
  /// when the detector misses).
  double max_missed_time_s = 1.0;
  /// A coasting track is reported for this long after its last detection, seconds; after that
  /// it is kept (hidden) until max_missed_time_s, so that the person keeps their id, but its
  /// prediction, extrapolated from the last few boxes, is no longer given as a person.
  double max_reported_coast_s = 0.33;
  /// When update() is given the frame, a coasting track is dropped as soon as the depth at its
  /// predicted box lies farther than its distance + this (the person has gone: the box shows
  /// what was behind them) or holds no valid depth; nearer depth (an occluder) keeps it, metres.
  double coast_depth_tolerance_m = 0.4;
  /// A coasting track whose torso region shows less than this share of the person
  /// (visible_fraction, orient/evaluation.hpp, at its predicted box and position) is hidden
  /// behind something nearer: kept, so the person keeps their id when they come out, but not
  /// reported (Track::hidden) and never the target. 0 reports every coasting track.
  double min_visible_fraction = 0.5;
  /// A coasting track whose predicted box lies at least this share inside the box of a track a
  /// detection updated this frame, at least 0.8 times its height (as near or nearer), is hidden:
  /// the person has walked behind that one, or it is a ghost of that one whose distance the
  /// depth tests would take for its own. 0 turns this off.
  double hidden_cover = 0.5;
  /// A coasting track restarts at a detection no track took that overlaps its box by IoU above
  /// this (keeping its id): the same person after a jump the gate refused, who would otherwise be
  /// reported twice.
  double supersede_iou = 0.3;

  /// A track that a detection updated this frame reports the detection's box, not the
  /// filtered one: the filter lags a person who walks or turns and a camera that turns, and a
  /// lagging box is a false positive at IoU 0.5 (docs/results.md). A coasting track reports its
  /// prediction; the position and rates always come from the filter.
  bool report_detection_box = true;

  /// How the tracks' positions are computed from box and distance.
  PositionParams position;

  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// One tracked person.
struct Track {
  int id = 0;            ///< stable over the track's life, never reused by one tracker
  /// The upper-body box, pixels: this update's detection's (report_detection_box) or the
  /// filtered one; the prediction while missed.
  Box box;
  double depth_m = 0.0;  ///< d_c: the nearest torso surface's distance along the optical axis, m
  /// Torso centre in G (torso_centre_g of box and depth_m), metres.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  /// Rate of position_m in G, metres per second.
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  int age = 0;                    ///< frames since the track started
  int hits = 0;                   ///< frames with a detection
  int misses = 0;                 ///< consecutive frames without one
  /// Index into this update's detections of the one that updated (or restarted) the track;
  /// -1 when it coasted. The detection's box is this frame's own view of the person.
  int detection = -1;
  double last_detection_s = 0.0;  ///< timestamp of its latest detection
  bool confirmed = false;
  /// Coasting behind something nearer (BoxTrackerParams::min_visible_fraction, hidden_cover)
  /// or for longer than max_reported_coast_s: kept for its id, not to be reported as seen this
  /// frame.
  bool hidden = false;
  bool target = false;  ///< the largest reported box (the nearest person)
  /// Given as a person this frame: confirmed and not hidden.
  bool reported() const { return confirmed && !hidden; }
};

/// Tracks people's upper-body boxes over time.
class BoxTracker {
 public:
  using Params = BoxTrackerParams;
  virtual ~BoxTracker() = default;
  BoxTracker(const BoxTracker&) = delete;
  BoxTracker& operator=(const BoxTracker&) = delete;

  /// `camera` gives tracks their position in G. Throws InvalidParams naming the field for
  /// invalid params or camera.
  static std::unique_ptr<BoxTracker> create(const BoxTrackerParams& params, const Camera& camera);

  /// One frame's detections at `timestamp_s`: predict every track to the timestamp, assign
  /// detections (Hungarian on gated Mahalanobis + IoU cost), update, start tentative tracks from
  /// unassigned detections, drop tracks missed for longer than max_missed_time_s, pick the
  /// target. Returns every current track (tentative ones with confirmed = false, those not to be
  /// reported with hidden = true), oldest first.
  /// An equal timestamp updates without predicting; an earlier one (a new recording) resets the
  /// tracker first. `frame` (may be null) is the depth frame the detections came from: with it,
  /// coasting tracks whose place is now empty are dropped (coast_depth_tolerance_m). Throws
  /// BadInput for a non-finite timestamp, a detection with an empty or non-finite box or a
  /// non-positive depth_m, or an invalid frame or one not of the camera's size.
  virtual std::vector<Track> update(const std::vector<Detection>& detections, double timestamp_s,
                                    const DepthFrame* frame) = 0;
  /// update() without the frame: tracks coast for max_missed_time_s whatever the depth shows.
  std::vector<Track> update(const std::vector<Detection>& detections, double timestamp_s) {
    return update(detections, timestamp_s, nullptr);
  }

  /// The tracks after the latest update.
  virtual const std::vector<Track>& tracks() const = 0;
  /// The target of the latest update; empty when no track is confirmed.
  virtual std::optional<Track> target() const = 0;
  /// Forgets every track (ids keep counting up).
  virtual void reset() = 0;

 protected:
  BoxTracker() = default;
};

}  // namespace orient
