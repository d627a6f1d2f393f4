#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "orient/error.hpp"
#include "orient/evaluation.hpp"
#include "orient/kalman.hpp"
#include "orient/tracker.hpp"

namespace orient {
namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("BoxTrackerParams.") + field + " " + why);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

// Eq. 3's state layout.
enum : int { kXc, kYc, kDc, kW, kH, kVx, kVy, kVd, kStates };
constexpr int kMeasured = 5;         // x_c, y_c, d_c, w, h
constexpr double kMinDepthM = 0.05;  // a prediction that runs through the camera stops here
constexpr double kVelocityStepS = 0.05;
constexpr double kHiddenHeightRatio = 0.8;  // hide_behind_seen: "as tall or nearly"

class BoxTrackerImpl final : public BoxTracker {
 public:
  BoxTrackerImpl(const BoxTrackerParams& params, const Camera& camera)
      : p_(params), camera_(camera) {
    H_ = Eigen::MatrixXd::Zero(kMeasured, kStates);
    for (int i = 0; i < kMeasured; ++i) H_(i, i) = 1.0;
  }

  std::vector<Track> update(const std::vector<Detection>& detections, double timestamp_s,
                            const DepthFrame* frame) override {
    check(detections, timestamp_s);
    if (frame) {
      frame->validate();
      if (frame->width() != camera_.pinhole.width || frame->height() != camera_.pinhole.height)
        throw BadInput("BoxTracker::update", "the frame's size is not the camera's");
    }
    if (last_t_ && timestamp_s < *last_t_) reset();
    if (last_t_ && timestamp_s > *last_t_) predict(timestamp_s - *last_t_);
    last_t_ = timestamp_s;
    ++updates_;

    // Stale tracks go before assignment: a filter this uncertain would accept anything.
    tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                                 [&](const Internal& t) {
                                   return timestamp_s - t.track.last_detection_s >
                                              p_.max_missed_time_s ||
                                          !in_view(t);
                                 }),
                  tracks_.end());

    const std::vector<Measurement> z = measurements(detections);
    const std::vector<int> match = assign(detections, z);
    std::vector<bool> used(detections.size(), false);
    std::vector<Internal> kept;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      Internal& t = tracks_[i];
      ++t.track.age;
      t.track.detection = match[i];
      if (match[i] >= 0) {
        t.kf.update(z[static_cast<std::size_t>(match[i])]);
        used[static_cast<std::size_t>(match[i])] = true;
        ++t.track.hits;
        t.track.misses = 0;
        t.track.last_detection_s = timestamp_s;
        t.track.confirmed |= t.track.hits >= p_.min_hits;
        t.track.hidden = false;
      } else {
        ++t.track.misses;
        // A track that misses before its min_hits-th detection was a false alarm (one confirmed
        // at the start included).
        if (t.track.hits < p_.min_hits) continue;
        if (frame && !still_there(t, *frame)) continue;
        t.track.hidden = timestamp_s - t.track.last_detection_s > p_.max_reported_coast_s ||
                         (frame && hidden(t, *frame));
      }
      kept.push_back(std::move(t));
    }
    // A coasting track whose place an unassigned detection now covers is that person after a
    // jump the gate refused: the track restarts at the detection, keeping its id, rather than
    // coasting beside a new track of the same person.
    for (Internal& t : kept) {
      if (t.track.misses == 0) continue;
      int best = -1;
      double best_iou = p_.supersede_iou;
      for (std::size_t j = 0; j < detections.size(); ++j) {
        const double o = iou(box_of(t.kf.state()), detections[j].box);
        if (!used[j] && o > best_iou) best = static_cast<int>(j), best_iou = o;
      }
      if (best < 0) continue;
      used[static_cast<std::size_t>(best)] = true;
      Internal restarted = start(detections[static_cast<std::size_t>(best)], timestamp_s);
      restarted.track = t.track;
      ++restarted.track.hits;
      restarted.track.misses = 0;
      restarted.track.last_detection_s = timestamp_s;
      restarted.track.detection = best;
      restarted.track.hidden = false;
      t = std::move(restarted);
    }
    hide_behind_seen(kept, detections);
    for (std::size_t j = 0; j < detections.size(); ++j)
      if (!used[j]) {
        kept.push_back(start(detections[j], timestamp_s));
        kept.back().track.detection = static_cast<int>(j);
      }
    tracks_ = std::move(kept);

    publish(detections);
    return published_;
  }

  const std::vector<Track>& tracks() const override { return published_; }

  std::optional<Track> target() const override {
    for (const Track& t : published_)
      if (t.target) return t;
    return std::nullopt;
  }

  void reset() override {
    tracks_.clear();
    published_.clear();
    last_t_.reset();
    updates_ = 0;
  }

 private:
  struct Internal {
    KalmanFilter kf;
    Track track;
  };

  static void check(const std::vector<Detection>& detections, double timestamp_s) {
    if (!std::isfinite(timestamp_s))
      throw BadInput("BoxTracker::update", "timestamp_s is not finite");
    for (std::size_t j = 0; j < detections.size(); ++j) {
      const Detection& d = detections[j];
      const bool finite = std::isfinite(d.box.x) && std::isfinite(d.box.y) &&
                          std::isfinite(d.box.w) && std::isfinite(d.box.h);
      if (!finite || d.box.empty() || !positive(d.depth_m))
        throw BadInput("BoxTracker::update",
                       "detection " + std::to_string(j) +
                           " needs a finite non-empty box and a positive depth_m");
    }
  }

  Eigen::MatrixXd measurement_noise(double box_h) const {
    const double c = p_.centre_measurement_std_rel * box_h, s = p_.size_measurement_std_rel * box_h;
    Eigen::VectorXd r(kMeasured);
    r << c * c, c * c, p_.distance_measurement_std_m * p_.distance_measurement_std_m, s * s, s * s;
    return r.asDiagonal();
  }

  std::vector<Measurement> measurements(const std::vector<Detection>& detections) const {
    std::vector<Measurement> z;
    for (const Detection& d : detections) {
      Eigen::VectorXd v(kMeasured);
      v << d.box.cx(), d.box.cy(), d.depth_m, d.box.w, d.box.h;
      z.push_back({v, H_, measurement_noise(d.box.h), {}});
    }
    return z;
  }

  std::vector<int> assign(const std::vector<Detection>& detections,
                          const std::vector<Measurement>& z) const {
    const double inf = std::numeric_limits<double>::infinity();
    Eigen::MatrixXd cost(static_cast<Eigen::Index>(tracks_.size()),
                         static_cast<Eigen::Index>(detections.size()));
    for (std::size_t i = 0; i < tracks_.size(); ++i)
      for (std::size_t j = 0; j < detections.size(); ++j) {
        const double m2 = tracks_[i].kf.mahalanobis2(z[j]);
        cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            m2 <= p_.gate_mahalanobis2
                ? m2 + p_.iou_cost_weight *
                           (1.0 - iou(box_of(tracks_[i].kf.state()), detections[j].box))
                : inf;
      }
    return solve_assignment(cost);
  }

  // Eq. 3: x_c, y_c, d_c integrate their rates; w, h and the rates are random walks. Q is
  // diagonal like Eq. 3's independent epsilons, scaled from per-frame at the reference rate.
  void predict(double dt) {
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(kStates, kStates);
    F(kXc, kVx) = F(kYc, kVy) = F(kDc, kVd) = dt;
    Eigen::VectorXd q(kStates);
    q << p_.centre_noise, p_.centre_noise, p_.distance_noise, p_.size_noise, p_.size_noise,
        p_.centre_velocity_noise, p_.centre_velocity_noise, p_.distance_velocity_noise;
    const Eigen::MatrixXd Q = (q * (dt * p_.noise_reference_fps)).asDiagonal();
    for (Internal& t : tracks_) t.kf.predict(F, Q);
  }

  Internal start(const Detection& d, double timestamp_s) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(kStates);
    x << d.box.cx(), d.box.cy(), d.depth_m, d.box.w, d.box.h, 0.0, 0.0, 0.0;
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(kStates, kStates);
    P.topLeftCorner(kMeasured, kMeasured) = measurement_noise(d.box.h);
    P(kVx, kVx) = P(kVy, kVy) = p_.initial_velocity_std_px_s * p_.initial_velocity_std_px_s;
    P(kVd, kVd) = p_.initial_distance_velocity_std_mps * p_.initial_distance_velocity_std_mps;
    Track t;
    t.id = next_id_++;
    t.age = 1;
    t.hits = 1;
    t.last_detection_s = timestamp_s;
    t.confirmed = p_.min_hits <= 1 || (p_.confirm_at_start && updates_ <= p_.min_hits);
    return {KalmanFilter(x, P), t};
  }

  static Box box_of(const Eigen::VectorXd& x) {
    return Box::from_center(x(kXc), x(kYc), std::max(1.0, x(kW)), std::max(1.0, x(kH)));
  }

  bool in_view(const Internal& t) const {
    const Box b = box_of(t.kf.state());
    return b.right() > 0.0 && b.bottom() > 0.0 && b.x < camera_.pinhole.width &&
           b.y < camera_.pinhole.height;
  }

  // A coasting track is kept while the depth at its predicted box still shows something at its
  // distance or nearer (an occluder hides the person); seeing farther through it, or nothing,
  // means the person has gone and the prediction would report an empty place.
  bool still_there(const Internal& t, const DepthFrame& frame) const {
    const std::optional<double> surface =
        torso_surface_depth_m(frame, camera_, box_of(t.kf.state()), p_.position);
    return surface && *surface <= t.kf.state()(kDc) + p_.coast_depth_tolerance_m;
  }

  // Too little of a coasting track's torso shows at its distance: somebody or something nearer
  // covers it. Reporting the prediction would place a box where the frame shows the occluder.
  bool hidden(const Internal& t, const DepthFrame& frame) const {
    return visible_fraction(frame, camera_, box_of(t.kf.state()), position_of(t.kf.state()),
                            p_.position) < p_.min_visible_fraction;
  }

  // A coasting track whose box lies mostly inside the box of somebody seen this frame, who is as
  // near or nearer (box as tall or nearly), is behind them or a ghost of them. The depth tests
  // miss this when the track's distance was measured on that person.
  void hide_behind_seen(std::vector<Internal>& tracks,
                        const std::vector<Detection>& detections) const {
    if (p_.hidden_cover <= 0.0) return;
    for (Internal& t : tracks) {
      if (t.track.misses == 0 || t.track.hidden) continue;
      const Box b = box_of(t.kf.state());
      t.track.hidden = std::any_of(tracks.begin(), tracks.end(), [&](const Internal& o) {
        if (o.track.detection < 0) return false;
        const Box& seen = detections[static_cast<std::size_t>(o.track.detection)].box;
        return seen.h >= kHiddenHeightRatio * b.h && inside_share(b, seen) >= p_.hidden_cover;
      });
    }
  }

  Eigen::Vector3d position_of(const Eigen::VectorXd& x) const {
    return torso_centre_g(box_of(x), std::max(kMinDepthM, x(kDc)), camera_, p_.position);
  }

  void publish(const std::vector<Detection>& detections) {
    published_.clear();
    for (Internal& t : tracks_) {
      const Eigen::VectorXd& x = t.kf.state();
      Track& out = t.track;
      out.box = p_.report_detection_box && out.detection >= 0
                    ? detections[static_cast<std::size_t>(out.detection)].box
                    : box_of(x);
      out.depth_m = std::max(kMinDepthM, x(kDc));
      out.position_m = position_of(x);
      // G's velocity through the (non-linear) box-and-depth-to-G map, by central differences.
      Eigen::VectorXd ahead = x, behind = x;
      for (int k = 0; k < 3; ++k) {
        ahead(kXc + k) += kVelocityStepS * x(kVx + k);
        behind(kXc + k) -= kVelocityStepS * x(kVx + k);
      }
      out.velocity_mps = (position_of(ahead) - position_of(behind)) / (2.0 * kVelocityStepS);
      out.target = false;
      published_.push_back(out);
    }
    // Section 3.1: the target is the person with the largest box, the nearest.
    Track* best = nullptr;
    for (Track& t : published_)
      if (t.reported() && (!best || t.box.area() > best->box.area())) best = &t;
    if (best) best->target = true;
  }

  BoxTrackerParams p_;
  Camera camera_;
  Eigen::MatrixXd H_;
  std::vector<Internal> tracks_;
  std::vector<Track> published_;
  std::optional<double> last_t_;
  int updates_ = 0;  ///< since creation or reset()
  int next_id_ = 1;
};

}  // namespace

void BoxTrackerParams::validate() const {
  require(non_negative(centre_noise), "centre_noise", "must be non-negative");
  require(non_negative(size_noise), "size_noise", "must be non-negative");
  require(non_negative(distance_noise), "distance_noise", "must be non-negative");
  require(non_negative(centre_velocity_noise), "centre_velocity_noise", "must be non-negative");
  require(non_negative(distance_velocity_noise), "distance_velocity_noise", "must be non-negative");
  require(positive(noise_reference_fps), "noise_reference_fps", "must be positive");
  require(positive(centre_measurement_std_rel), "centre_measurement_std_rel", "must be positive");
  require(positive(size_measurement_std_rel), "size_measurement_std_rel", "must be positive");
  require(positive(distance_measurement_std_m), "distance_measurement_std_m", "must be positive");
  require(positive(initial_velocity_std_px_s), "initial_velocity_std_px_s", "must be positive");
  require(positive(initial_distance_velocity_std_mps), "initial_distance_velocity_std_mps",
          "must be positive");
  require(positive(gate_mahalanobis2), "gate_mahalanobis2", "must be positive");
  require(non_negative(iou_cost_weight), "iou_cost_weight", "must be non-negative");
  require(min_hits >= 1, "min_hits", "must be at least 1");
  require(std::isfinite(hidden_cover) && hidden_cover >= 0.0 && hidden_cover <= 1.0, "hidden_cover",
          "must be in [0, 1]");
  require(non_negative(max_missed_time_s), "max_missed_time_s", "must be non-negative");
  require(positive(coast_depth_tolerance_m), "coast_depth_tolerance_m", "must be positive");
  require(non_negative(max_reported_coast_s), "max_reported_coast_s", "must be non-negative");
  require(std::isfinite(min_visible_fraction) && min_visible_fraction >= 0.0 &&
              min_visible_fraction <= 1.0,
          "min_visible_fraction", "must be in [0, 1]");
  require(non_negative(supersede_iou) && supersede_iou < 1.0, "supersede_iou", "must be in [0, 1)");
  position.validate();
}

std::unique_ptr<BoxTracker> BoxTracker::create(const BoxTrackerParams& params,
                                               const Camera& camera) {
  params.validate();
  camera.validate();
  return std::make_unique<BoxTrackerImpl>(params, camera);
}

}  // namespace orient
