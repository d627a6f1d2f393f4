#include "orient/sim/motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kGravity = 9.81;

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw InvalidParams(field + " " + why);
}

void require_range(double v, double lo, double hi, const std::string& field) {
  require(std::isfinite(v) && v >= lo && v <= hi, field,
          "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
              std::to_string(v));
}

/// Minimum-jerk ramp: 0 -> 1 with zero velocity and acceleration at both ends.
double ease(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

/// Swing-foot travel 0 -> 1: leaves at 0.4 of its mean speed (the foot is already moving at
/// toe-off) and lands at rest (cubic Hermite, monotonic for this start slope).
double swing_travel(double x) {
  x = std::clamp(x, 0.0, 1.0);
  constexpr double kStartSlope = 0.4;
  return kStartSlope * x * (1.0 - x) * (1.0 - x) + x * x * (3.0 - 2.0 * x);
}

/// Swing-foot lift 0 -> 1 -> 0, peaking at 30 % of the swing and starting and ending flat.
double swing_lift(double x) {
  x = std::clamp(x, 0.0, 1.0);
  constexpr double kPeak = 0.08688;  // 0.3^1.2 * 0.7^2.8
  return std::pow(x, 1.2) * std::pow(1.0 - x, 2.8) / kPeak;
}

Vector2d unit(double yaw_deg) { return {std::cos(deg2rad(yaw_deg)), std::sin(deg2rad(yaw_deg))}; }
/// The body's right for a heading: forward rotated clockwise by 90 degrees.
Vector2d right_of(double yaw_deg) { return unit(yaw_deg - 90.0); }
double yaw_of(const Vector2d& v) { return rad2deg(std::atan2(v.y(), v.x())); }

/// Stride length (m, one full gait cycle) from speed, for forward walking (Alexander 1984).
double stride_m(double speed_mps, double hip_height_m) {
  const double froude = speed_mps * speed_mps / (kGravity * hip_height_m);
  return 2.3 * hip_height_m * std::pow(froude, 0.3);
}

// ---- gestures -----------------------------------------------------------------------------

struct ArmSpec {
  bool at_rest;  ///< keep the subject's rest arm
  double flexion, abduction, rotation, elbow;
};
constexpr ArmSpec kRest{true, 0, 0, 0, 0};

struct GestureSpec {
  const char* name;
  ArmSpec left, right;
  double neck_yaw_deg;
};

// Arms as ArmPose angles; the same numbers on both sides are mirror images. Overhead arms use a
// negative abduction: after a flexion past 90 degrees abduction swings the arm inward. The
// hands-on-hips, arms-crossed, wave and hands-on-head rows were found by searching the angles
// that put hand and elbow where those gestures put them on a 1.75 m subject.
constexpr std::array<GestureSpec, kNumGestures + 1> kGestures = {{
    {"neutral", kRest, kRest, 0.0},
    {"arms_up", {false, 170, -10, 0, 6}, {false, 170, -10, 0, 6}, 0.0},
    {"t_pose", {false, 0, 90, 0, 4}, {false, 0, 90, 0, 4}, 0.0},
    {"hands_on_hips", {false, -5, 55, 85, 105}, {false, -5, 55, 85, 105}, 0.0},
    {"raise_left_arm", {false, 165, -8, 0, 8}, kRest, 0.0},
    {"raise_right_arm", kRest, {false, 165, -8, 0, 8}, 0.0},
    {"point_left", {false, 40, 88, 0, 4}, kRest, 35.0},
    {"point_right", kRest, {false, 40, 88, 0, 4}, -35.0},
    {"arms_crossed", {false, 33, 0, 80, 104}, {false, 28, 0, 80, 100}, 0.0},
    {"wave", kRest, {false, 5, 95, -80, 110}, 0.0},
    {"hands_on_head", {false, 0, 145, -90, 105}, {false, 0, 145, -90, 105}, 0.0},
}};
constexpr int kWaveId = static_cast<int>(Gesture::wave);
constexpr double kWaveHz = 1.8, kWaveDeg = 25.0;

void require_gesture(int id) {
  require(id >= 0 && id <= kNumGestures, "gesture",
          "must be 0 (neutral) .. " + std::to_string(kNumGestures) + ", got " + std::to_string(id));
}

// ---- ground trajectories ------------------------------------------------------------------

/// Where the walked path point is at one instant (no sway) and how busy the legs are.
struct Ground {
  Vector2d xy = Vector2d::Zero();
  double yaw_deg = 0.0;  ///< body heading psi
  Vector2d velocity = Vector2d::Zero();
  double activity = 0.0;  ///< 0 standing .. 1 cruising: scales bob, sway and arm swing
};
using GroundFn = std::function<Ground(double)>;

/// A path with rounded corners, timed by a speed profile that slows for corners and stops at the
/// ends: arc length s(t) from a table integrated once.
class PathTrack {
 public:
  PathTrack(const Path& path, const WalkParams& p) : speed_(p.speed_mps) {
    std::vector<Vector2d> w;
    for (const Vector2d& q : path.waypoints) {
      if (w.empty() || (q - w.back()).norm() > 0.01) w.push_back(q);
    }
    require(w.size() >= 2, "Path::waypoints", "needs at least 2 distinct points");
    build_pieces(w, p);
    build_timing(p);
  }

  double duration_s() const { return times_.back(); }

  /// tau: time since departure; before 0 and after the end the path point stands still.
  Ground at(double tau, double yaw_offset_deg) const {
    const double s = arc_at(tau);
    const bool moving = tau > 0.0 && tau < duration_s();
    const double v = moving ? speed_at(s) : 0.0;
    // The body turns slightly ahead of the path point, as people look into a turn.
    const double yaw = heading_at(std::min(s + kLookAheadM, length_)) + yaw_offset_deg;
    return {position_at(s), wrap_deg(yaw), v * unit(heading_at(s)), v / speed_};
  }

 private:
  static constexpr double kLookAheadM = 0.12;
  static constexpr double kStepM = 0.005;  // arc-length step of the timing table
  struct Piece {
    Vector2d p0;
    double heading0_deg, curvature, s0, length;  // curvature > 0 turns left, 1/m
  };
  struct Slow {
    double s0, s1, speed;  // on [s0, s1] the speed is at most `speed`
  };

  void build_pieces(const std::vector<Vector2d>& w, const WalkParams& p) {
    const std::size_t n = w.size();
    std::vector<double> trim(n, 0.0), radius(n, 0.0), turn(n, 0.0);
    for (std::size_t k = 1; k + 1 < n; ++k) {
      turn[k] = deg2rad(diff_deg(yaw_of(w[k + 1] - w[k]), yaw_of(w[k] - w[k - 1])));
      const double half = 0.5 * std::abs(turn[k]);
      if (half < 1e-4) continue;
      const double room = 0.45 * std::min((w[k] - w[k - 1]).norm(), (w[k + 1] - w[k]).norm());
      trim[k] = std::min(p.corner_radius_m * std::tan(half), room);
      radius[k] = trim[k] / std::tan(half);
    }
    double s = 0.0;
    auto push = [&](const Vector2d& from, double heading, double curvature, double len) {
      if (len <= 1e-9) return;
      pieces_.push_back({from, heading, curvature, s, len});
      s += len;
    };
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const Vector2d dir = (w[k + 1] - w[k]).normalized();
      const double heading = yaw_of(dir);
      const Vector2d a = w[k] + trim[k] * dir, b = w[k + 1] - trim[k + 1] * dir;
      push(a, heading, 0.0, (b - a).norm());
      if (k + 2 < n && radius[k + 1] > 0.0) {
        const double r = radius[k + 1], speed_cap = deg2rad(p.max_turn_rate_deg_s) * r;
        // Slower for sharper corners (cos of half the turn), and never turning too fast.
        const double v_corner =
            std::clamp(std::min(speed_ * std::cos(0.5 * turn[k + 1]), speed_cap), 0.05, speed_);
        slow_.push_back({s, s + r * std::abs(turn[k + 1]), v_corner});
        push(b, heading, (turn[k + 1] > 0 ? 1.0 : -1.0) / r, r * std::abs(turn[k + 1]));
      }
    }
    length_ = s;
    slow_.push_back({0.0, 0.0, 0.0});
    slow_.push_back({length_, length_, 0.0});
  }

  void build_timing(const WalkParams& p) {
    accel_ = p.accel_mps2;
    const int steps = std::max(1, static_cast<int>(std::ceil(length_ / kStepM)));
    step_ = length_ / steps;
    times_.assign(static_cast<std::size_t>(steps) + 1, 0.0);
    for (int k = 0; k < steps; ++k) {
      times_[static_cast<std::size_t>(k) + 1] =
          times_[static_cast<std::size_t>(k)] + step_ / speed_at((k + 0.5) * step_);
    }
  }

  double speed_at(double s) const {
    double v = speed_;
    for (const Slow& c : slow_) {
      const double dist = s < c.s0 ? c.s0 - s : (s > c.s1 ? s - c.s1 : 0.0);
      v = std::min(v, std::sqrt(c.speed * c.speed + 2.0 * accel_ * dist));
    }
    return std::max(v, 1e-3);
  }

  double arc_at(double tau) const {
    if (tau <= 0.0) return 0.0;
    if (tau >= duration_s()) return length_;
    const auto it = std::upper_bound(times_.begin(), times_.end(), tau);
    const auto k = static_cast<std::size_t>(it - times_.begin()) - 1;
    const double f = (tau - times_[k]) / (times_[k + 1] - times_[k]);
    return (static_cast<double>(k) + f) * step_;
  }

  const Piece& piece_at(double s) const {
    auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                               [](double x, const Piece& q) { return x < q.s0; });
    return it == pieces_.begin() ? pieces_.front() : *std::prev(it);
  }

  Vector2d position_at(double s) const {
    const Piece& q = piece_at(s);
    const double d = std::clamp(s - q.s0, 0.0, q.length), h0 = deg2rad(q.heading0_deg);
    if (q.curvature == 0.0) return q.p0 + d * unit(q.heading0_deg);
    const double h = h0 + q.curvature * d;
    return q.p0 + Vector2d(std::sin(h) - std::sin(h0), std::cos(h0) - std::cos(h)) / q.curvature;
  }

  double heading_at(double s) const {
    const Piece& q = piece_at(s);
    return q.heading0_deg + rad2deg(q.curvature * std::clamp(s - q.s0, 0.0, q.length));
  }

  double speed_;
  double accel_ = 0.8;
  double length_ = 0.0, step_ = 0.0;
  std::vector<Piece> pieces_;
  std::vector<Slow> slow_;
  std::vector<double> times_;
};

// ---- gait ---------------------------------------------------------------------------------

/// How the legs step and the upper body moves with them (all at full activity).
struct Gait {
  double start_s = 0.0, end_s = 0.0;  ///< stepping window; none when end_s <= start_s
  double cadence_hz = 1.0;            ///< strides (two steps) per second
  double duty = 0.62;                 ///< stance share of a stride
  double stance_point = 0.5;          ///< share of stance at which the pelvis passes the foot
  double step_width_m = 0.1;          ///< between the foot centres while stepping
  double toe_out_deg = 7.0;
  double lift_m = 0.045;             ///< extra swing-foot height at mid-swing
  double heel_strike_deg = 14.0;     ///< toes up at heel strike on a full-length stride
  double toe_off_deg = 65.0;         ///< heel up at toe-off on a full-length stride
  double full_stride_m = 1.3;        ///< stride at which the foot rolls fully
  double bob_m = 0.0, sway_m = 0.0;  ///< pelvis vertical / lateral excursion
  double crouch_m = 0.0;             ///< pelvis lowered while stepping (knees never locked)
  double arm_swing_deg = 0.0, arm_offset_deg = 0.0, elbow_swing_deg = 0.0;
  double twist_deg = 0.0, lean_deg = 0.0;
  bool active() const { return end_s > start_s; }
};

/// Slow postural drift while standing: a sum of incommensurate sines per channel.
class Drift {
 public:
  Drift() = default;
  explicit Drift(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi), freq(0.05, 0.45);
    for (auto& channel : waves_) {
      for (auto& w : channel) w = {freq(rng), phase(rng)};
    }
  }
  /// Channel c at time t, in -1..1.
  double operator()(std::size_t c, double t) const {
    double v = 0.0;
    for (const auto& [f, ph] : waves_[c]) v += std::sin(2.0 * kPi * f * t + ph);
    return v / 3.0;
  }
  enum Channel : std::size_t {
    ap,
    ml,
    yaw,
    neck_yaw,
    neck_pitch,
    arm_l,
    arm_r,
    elbow_l,
    elbow_r,
    count
  };

 private:
  std::array<std::array<std::pair<double, double>, 3>, count> waves_{};
};

/// A foothold: where a foot is put down flat and how much it rolls on and off it.
struct Foothold {
  Vector2d xy = Vector2d::Zero();  ///< ankle's floor point when the foot is flat
  double yaw_deg = 0.0;
  double strike_deg = 0.0, push_deg = 0.0;  ///< toes-up at heel strike, heel-up at toe-off
};

struct FootPose {
  Vector3d ankle;
  Vector3d forward;  ///< unit, along the sole toward the toes
};

/// The one Behaviour implementation: a ground trajectory, a gait over it and an upper-body pose.
class Locomotion final : public Behaviour {
 public:
  struct Config {
    GroundFn ground;
    Gait gait;
    Pose base;                   ///< arms and head when not swinging (rest or a gesture)
    std::optional<int> gesture;  ///< reported while standing
    double duration_s = 0.0;
    double sway_scale = 1.0;
    double weight_shift_m = 0.0;  ///< standing: pelvis over one foot (+ = toward the right)
    double rest_width_m = 0.18;   ///< standing: between the foot centres
    double rest_toe_out_deg = 8.0;
    Drift drift;
    double wave_phase = 0.0;
  };

  Locomotion(const Subject& subject, Config c)
      : subject_(subject), sk_(skeleton(subject)), c_(std::move(c)) {
    const double a = sk_.thigh_m, b = sk_.shin_m;
    // Longest hip-to-ankle reach we let the solver use: the knee keeps 4 degrees of bend.
    reach_m_ = std::sqrt(a * a + b * b + 2.0 * a * b * std::cos(deg2rad(4.0)));
  }

  double duration_s() const override { return c_.duration_s; }

  MotionSample sample(double t) const override {
    const Ground g = c_.ground(t);
    const Gait& gait = c_.gait;
    const double e = std::clamp(g.activity, 0.0, 1.0);
    const double still = (1.0 - e) * c_.sway_scale;
    const double phase = gait.active() ? gait.cadence_hz * (t - gait.start_s) : 0.0;

    MotionSample out;
    BodyState& st = out.state;
    st.yaw_deg = wrap_deg(g.yaw_deg + 0.8 * still * c_.drift(Drift::yaw, t));
    // Lateral sway over the stance foot, postural drift and weight shift while still.
    const double over_right = std::cos(2.0 * kPi * (phase - pass_phase(1)));
    const double lateral = e * gait.sway_m * over_right + (1.0 - e) * c_.weight_shift_m +
                           0.006 * still * c_.drift(Drift::ml, t);
    const double ahead = 0.012 * still * c_.drift(Drift::ap, t);
    st.floor_xy = g.xy + lateral * right_of(st.yaw_deg) + ahead * unit(st.yaw_deg);

    st.pose = upper_body(t, e, still, phase);
    const std::array<FootPose, 2> feet = {foot(0, t), foot(1, t)};
    st.pose.pelvis_height_m = pelvis_height(st, feet, e, phase);
    for (Side side : kSides) {
      const FootPose& f = feet[static_cast<std::size_t>(side_index(side))];
      st.pose.leg[side_index(side)] = solve_leg(subject_, st, side, f.ankle, f.forward);
    }
    out.velocity_mps = g.velocity;
    out.walking = g.velocity.norm() > 0.05;
    out.gesture = c_.gesture;
    return out;
  }

 private:
  /// Gait phase (in strides) at which the pelvis passes over leg i's foothold.
  double pass_phase(int leg) const {
    const Gait& g = c_.gait;
    return (1.0 - g.duty) + g.stance_point * g.duty + 0.5 * leg;
  }

  Pose upper_body(double t, double e, double still, double phase) const {
    const Gait& g = c_.gait;
    Pose p = c_.base;
    // Leg i swings first in each of its cycles (phase - i/2), lands at 1 - duty and is furthest
    // back at toe-off; arm i is furthest forward at the other foot's heel strike.
    auto arm_wave = [&](int i) { return std::cos(2.0 * kPi * (phase - 0.5 * i - (1.5 - g.duty))); };
    for (Side side : kSides) {
      const int i = side_index(side);
      ArmPose& a = p.arm[i];
      a.shoulder_flexion_deg +=
          e * (g.arm_offset_deg + g.arm_swing_deg * arm_wave(i)) +
          2.0 * still * c_.drift(Drift::arm_l + static_cast<std::size_t>(i), t);
      a.elbow_flexion_deg +=
          e * g.elbow_swing_deg * 0.5 * (1.0 + arm_wave(i)) +
          3.0 * still * c_.drift(Drift::elbow_l + static_cast<std::size_t>(i), t);
    }
    if (c_.gesture == kWaveId) {
      p.arm[side_index(Side::right)].elbow_flexion_deg +=
          kWaveDeg * std::sin(2.0 * kPi * kWaveHz * t + c_.wave_phase);
    }
    // The chest turns with the forward arm; the head keeps looking ahead.
    p.spine_twist_deg += e * g.twist_deg * arm_wave(1);
    p.neck_yaw_deg +=
        -0.7 * e * g.twist_deg * arm_wave(1) + 5.0 * still * c_.drift(Drift::neck_yaw, t);
    p.neck_pitch_deg += e * 4.0 + 3.0 * still * c_.drift(Drift::neck_pitch, t);
    p.spine_lean_deg += e * g.lean_deg;
    // Standing on one leg tilts the chest back over the feet (contrapposto).
    constexpr double kSideBendDegPerM = 60.0;
    p.spine_side_deg -= (1.0 - e) * kSideBendDegPerM * c_.weight_shift_m;
    return p;
  }

  /// Pelvis height offset: the gait bob, lowered where a leg could not otherwise reach its foot.
  double pelvis_height(const BodyState& st, const std::array<FootPose, 2>& feet, double e,
                       double phase) const {
    const Gait& g = c_.gait;
    const double over_foot = std::cos(4.0 * kPi * (phase - pass_phase(0)));
    double z = sk_.hip_height_m - e * (g.crouch_m + g.bob_m * 0.5 * (1.0 - over_foot));
    const Vector2d right = right_of(st.yaw_deg);
    for (Side side : kSides) {
      const FootPose& f = feet[static_cast<std::size_t>(side_index(side))];
      const Vector2d hip = st.floor_xy + lateral_sign(side) * sk_.hip_half_sep_m * right;
      const double d2 = (f.ankle.head<2>() - hip).squaredNorm();
      if (d2 < reach_m_ * reach_m_) {
        z = std::min(z, f.ankle.z() + std::sqrt(reach_m_ * reach_m_ - d2));
      }
    }
    return z - sk_.hip_height_m;
  }

  // ---- footholds --------------------------------------------------------------------------

  /// Index of leg i's last foothold: the first one planned at or after the end of stepping,
  /// which becomes the closing stance.
  int last_hold(int leg) const {
    const Gait& g = c_.gait;
    const double n = g.cadence_hz * (g.end_s - g.start_s) - pass_phase(leg);
    return std::max(0, static_cast<int>(std::ceil(n)));
  }

  /// Foothold n of leg i without its roll: -1 is the initial standing place.
  Foothold hold_place(int leg, int n) const {
    const Gait& g = c_.gait;
    const Side side = kSides[static_cast<std::size_t>(leg)];
    const double s = lateral_sign(side);
    const bool rest = n < 0 || n >= last_hold(leg);
    const double t =
        n < 0 ? g.start_s : (rest ? g.end_s : g.start_s + (n + pass_phase(leg)) / g.cadence_hz);
    const Ground gr = c_.ground(t);
    const double width = rest ? c_.rest_width_m : g.step_width_m;
    Foothold h;
    h.xy = gr.xy + 0.5 * s * width * right_of(gr.yaw_deg);
    h.yaw_deg = wrap_deg(gr.yaw_deg - s * (rest ? c_.rest_toe_out_deg : g.toe_out_deg));
    return h;
  }

  /// Foothold n with its roll: the more the foot travels forward onto / off it, the more it rolls
  /// heel-to-toe (none at the standing places, when stepping in place or going backwards).
  Foothold hold(int leg, int n) const {
    Foothold h = hold_place(leg, n);
    if (n < 0 || n >= last_hold(leg)) return h;
    const Gait& g = c_.gait;
    const Vector2d fwd = unit(h.yaw_deg);
    auto roll = [&](const Vector2d& travel) {
      return std::clamp(travel.dot(fwd) / g.full_stride_m, 0.0, 1.0);
    };
    h.strike_deg = g.heel_strike_deg * roll(h.xy - hold_place(leg, n - 1).xy);
    h.push_deg = g.toe_off_deg * roll(hold_place(leg, n + 1).xy - h.xy);
    return h;
  }

  /// The foot on foothold h at stance progress q (0 = heel strike, 1 = toe-off): rolling about
  /// the heel first, flat, then heel-up about the toes (which bend in reality; here the rigid
  /// foot's tip dips under the floor for a moment, out of sight). Rolling that far lifts the
  /// ankle to ~15 cm and brings it forward ~10 cm at toe-off, which is what lets the trailing
  /// knee bend smoothly into the swing instead of locking.
  FootPose stance(const Foothold& h, double q) const {
    const double ha = sk_.ankle_height_m;
    const Vector3d fwd(std::cos(deg2rad(h.yaw_deg)), std::sin(deg2rad(h.yaw_deg)), 0.0);
    const Vector3d ankle(h.xy.x(), h.xy.y(), ha);
    double pitch = 0.0;
    Vector3d pivot = ankle;
    if (q < 0.15) {
      pitch = h.strike_deg * (1.0 - ease(q / 0.15));
      pivot = ankle - sk_.heel_behind_ankle_m * fwd - ha * Vector3d::UnitZ();
    } else if (q > 0.6) {
      pitch = -h.push_deg * std::pow((q - 0.6) / 0.4, 2.0);  // still rolling at toe-off
      pivot = ankle + 0.5 * sk_.foot_length_m * fwd - ha * Vector3d::UnitZ();
    }
    const Eigen::AngleAxisd r(deg2rad(pitch), fwd.cross(Vector3d::UnitZ()));
    return {pivot + r * (ankle - pivot), r * fwd};
  }

  FootPose flat(const Foothold& h) const { return stance(h, 0.5); }

  /// Leg i's foot at time t.
  FootPose foot(int leg, double t) const {
    const Gait& g = c_.gait;
    if (!g.active()) return flat(hold(leg, -1));
    const double u = g.cadence_hz * (t - g.start_s) - 0.5 * leg;
    if (u < 0.0) return flat(hold(leg, -1));
    const int n = static_cast<int>(std::floor(u));
    const int last = last_hold(leg);
    if (n > last) return flat(hold(leg, last));
    const double w = u - n, swing = 1.0 - g.duty;
    if (w >= swing) return stance(hold(leg, n), (w - swing) / g.duty);
    // Swing: from toe-off of the previous foothold to heel strike on this one.
    const FootPose a = stance(hold(leg, n - 1), 1.0), b = stance(hold(leg, n), 0.0);
    const double v = w / swing, travel = swing_travel(v), s = ease(v);
    Vector3d ankle = a.ankle + travel * (b.ankle - a.ankle);
    ankle.z() = a.ankle.z() + s * (b.ankle.z() - a.ankle.z()) + g.lift_m * swing_lift(v);
    const double pitch_a = rad2deg(std::asin(std::clamp(a.forward.z(), -1.0, 1.0)));
    const double pitch_b = rad2deg(std::asin(std::clamp(b.forward.z(), -1.0, 1.0)));
    const double yaw_a = yaw_of(a.forward.head<2>()), yaw_b = yaw_of(b.forward.head<2>());
    const double pitch = deg2rad(pitch_a + s * (pitch_b - pitch_a));
    const double yaw = deg2rad(yaw_a + s * diff_deg(yaw_b, yaw_a));
    return {ankle, Vector3d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                            std::sin(pitch))};
  }

  Subject subject_;
  Skeleton sk_;
  Config c_;
  double reach_m_ = 0.0;
};

/// Seeded personal variation shared by every behaviour.
struct Personal {
  double cadence_scale, arm_scale, width_m, toe_out_deg, lean_deg;
};

Personal personal(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {1.0 + 0.04 * u(rng), 1.0 + 0.3 * u(rng), 0.02 * u(rng), 3.0 * u(rng), 1.5 * u(rng)};
}

Locomotion::Config standing_config(const Subject& s, const Personal& me, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Locomotion::Config c;
  c.base = rest_pose(s);
  c.drift = Drift(rng);
  const Skeleton sk = skeleton(s);
  c.rest_width_m = std::max(0.10, 2.0 * sk.hip_half_sep_m * (1.05 + 0.25 * u(rng)) + me.width_m);
  c.rest_toe_out_deg = 8.0 + me.toe_out_deg;
  c.weight_shift_m = 0.03 * u(rng);
  c.wave_phase = kPi * u(rng);
  return c;
}

}  // namespace

// ---- public API ---------------------------------------------------------------------------

const char* gesture_name(int id) {
  require_gesture(id);
  return kGestures[static_cast<std::size_t>(id)].name;
}

Pose gesture_pose(const Subject& subject, int id, std::uint64_t seed) {
  require_gesture(id);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, 4.0);
  const GestureSpec& g = kGestures[static_cast<std::size_t>(id)];
  Pose p = rest_pose(subject);
  for (Side side : kSides) {
    const ArmSpec& a = side == Side::left ? g.left : g.right;
    if (a.at_rest) continue;
    p.arm[side_index(side)] = {a.flexion + jitter(rng), a.abduction + jitter(rng),
                               a.rotation + jitter(rng), std::max(0.0, a.elbow + jitter(rng))};
  }
  p.neck_yaw_deg = g.neck_yaw_deg + (g.neck_yaw_deg != 0.0 ? jitter(rng) : 0.0);
  return p;
}

void StandingParams::validate() const {
  require(floor_xy.allFinite(), "StandingParams::floor_xy", "must be finite");
  require(std::isfinite(yaw_deg), "StandingParams::yaw_deg", "must be finite");
  require(gesture >= 0 && gesture <= kNumGestures, "StandingParams::gesture",
          "must be 0.." + std::to_string(kNumGestures));
  require_range(duration_s, 0.0, 1e6, "StandingParams::duration_s");
  require_range(sway_scale, 0.0, 2.0, "StandingParams::sway_scale");
}

void TurningParams::validate() const {
  require(floor_xy.allFinite(), "TurningParams::floor_xy", "must be finite");
  require(std::isfinite(start_yaw_deg), "TurningParams::start_yaw_deg", "must be finite");
  require_range(turn_deg, -1080.0, 1080.0, "TurningParams::turn_deg");
  require_range(rate_deg_s, 20.0, 360.0, "TurningParams::rate_deg_s");
  require_range(start_s, 0.0, 1e6, "TurningParams::start_s");
}

void WalkParams::validate() const {
  if (mode == WalkMode::forward) {
    require_range(speed_mps, 0.5, 1.6, "WalkParams::speed_mps (forward)");
  } else {
    require_range(speed_mps, 0.2, 0.8, "WalkParams::speed_mps (backward / side-stepping)");
  }
  require_range(start_s, 0.0, 1e6, "WalkParams::start_s");
  require_range(corner_radius_m, 0.05, 2.0, "WalkParams::corner_radius_m");
  require_range(max_turn_rate_deg_s, 30.0, 720.0, "WalkParams::max_turn_rate_deg_s");
  require_range(accel_mps2, 0.2, 3.0, "WalkParams::accel_mps2");
}

std::unique_ptr<Behaviour> make_standing(const Subject& subject, const StandingParams& p) {
  subject.validate();
  p.validate();
  std::mt19937_64 rng(p.seed);
  const Personal me = personal(rng);
  Locomotion::Config c = standing_config(subject, me, rng);
  c.base = gesture_pose(subject, p.gesture, rng());
  c.gesture = p.gesture;
  c.duration_s = p.duration_s;
  c.sway_scale = p.sway_scale;
  const Ground g{p.floor_xy, wrap_deg(p.yaw_deg), Vector2d::Zero(), 0.0};
  c.ground = [g](double) { return g; };
  return std::make_unique<Locomotion>(subject, std::move(c));
}

std::unique_ptr<Behaviour> make_turning(const Subject& subject, const TurningParams& p) {
  subject.validate();
  p.validate();
  std::mt19937_64 rng(p.seed);
  const Personal me = personal(rng);
  Locomotion::Config c = standing_config(subject, me, rng);
  c.weight_shift_m = 0.0;
  const double turn_s = std::abs(p.turn_deg) / p.rate_deg_s;
  c.duration_s = p.start_s + turn_s;
  c.ground = [p, turn_s](double t) {
    const double x = turn_s > 0.0 ? (t - p.start_s) / turn_s : 1.0;
    const double busy = x > 0.0 && x < 1.0 ? std::sin(kPi * x) : 0.0;
    return Ground{p.floor_xy, wrap_deg(p.start_yaw_deg + p.turn_deg * ease(x)), Vector2d::Zero(),
                  0.35 * busy};
  };
  Gait& g = c.gait;
  g.start_s = p.start_s;
  g.end_s = p.start_s + turn_s;
  g.cadence_hz = 0.9 * me.cadence_scale;
  g.duty = 0.7;
  g.step_width_m = c.rest_width_m;
  g.toe_out_deg = c.rest_toe_out_deg;
  g.lift_m = 0.035;
  g.bob_m = 0.01;
  g.sway_m = 0.015;
  return std::make_unique<Locomotion>(subject, std::move(c));
}

std::unique_ptr<Behaviour> make_walk(const Subject& subject, const Path& path,
                                     const WalkParams& p) {
  subject.validate();
  p.validate();
  std::mt19937_64 rng(p.seed);
  const Personal me = personal(rng);
  Locomotion::Config c = standing_config(subject, me, rng);
  const auto track = std::make_shared<const PathTrack>(path, p);
  const double yaw_offset = p.mode == WalkMode::forward     ? 0.0
                            : p.mode == WalkMode::backward  ? 180.0
                            : p.mode == WalkMode::side_left ? -90.0
                                                            : 90.0;
  const double start = p.start_s;
  c.ground = [track, start, yaw_offset](double t) { return track->at(t - start, yaw_offset); };
  c.duration_s = start + track->duration_s();
  c.weight_shift_m = 0.0;

  const Skeleton sk = skeleton(subject);
  const double k = subject.stature_m / 1.75, v = p.speed_mps, hip = sk.hip_height_m;
  Gait& g = c.gait;
  g.start_s = start;
  g.end_s = start + track->duration_s();
  g.toe_out_deg = 7.0 + me.toe_out_deg;
  g.full_stride_m = 1.4 * hip;
  double stride = stride_m(v, hip);
  switch (p.mode) {
    case WalkMode::forward:
      g.duty = std::clamp(0.62 - 0.05 * (v - 1.2), 0.56, 0.68);
      // The foot lands well ahead of the hip and pushes off far behind. This, the bob and the
      // heel-rise timing were fitted to the normal knee-flexion curve at 1.3 m/s (RMS 8 deg).
      g.stance_point = 0.38;
      g.step_width_m = 0.10 * k + me.width_m;
      g.lift_m = 0.045;
      g.bob_m = 0.008 + 0.022 * v;
      g.crouch_m = 0.006 + 0.003 * v;
      g.sway_m = 0.032 - 0.012 * v;
      g.arm_swing_deg = me.arm_scale * (3.0 + 10.0 * v);
      g.arm_offset_deg = -5.0;  // arms swing further back than forward
      g.elbow_swing_deg = 6.0 + 6.0 * v;
      g.twist_deg = 1.5 + 2.5 * v;
      g.lean_deg = 1.0 + 2.5 * v + me.lean_deg;
      break;
    case WalkMode::backward:
      stride *= 0.65;
      g.duty = 0.65;
      g.stance_point = 0.58;
      g.step_width_m = 0.13 * k + me.width_m;
      g.lift_m = 0.05;
      g.bob_m = 0.01 + 0.01 * v;
      g.crouch_m = 0.012;
      g.sway_m = 0.025;
      g.arm_swing_deg = me.arm_scale * 4.0;
      g.lean_deg = -2.0;
      break;
    case WalkMode::side_left:
    case WalkMode::side_right:
      // Wide stance and short strides so the feet never cross.
      g.step_width_m = 0.34 * k;
      stride = std::min(0.5 * stride, 2.0 * (g.step_width_m - 0.16 * k));
      g.duty = 0.7;
      g.stance_point = 0.5;
      g.lift_m = 0.04;
      g.bob_m = 0.012;
      g.crouch_m = 0.015;
      g.sway_m = 0.0;
      g.arm_swing_deg = me.arm_scale * 2.0;
      g.lean_deg = 1.0;
      break;
  }
  g.cadence_hz = std::clamp(v / stride * me.cadence_scale, 0.6, 1.9);
  return std::make_unique<Locomotion>(subject, std::move(c));
}

Path straight_path(const Vector2d& from, const Vector2d& to) { return Path{{from, to}}; }

Path square_path(const Vector2d& centre, double heading_deg, double side_m, bool counter_clockwise,
                 int laps) {
  require(std::isfinite(side_m) && side_m > 0.0, "square_path side_m", "must be positive");
  require(laps >= 1, "square_path laps", "must be >= 1");
  const double a = 0.5 * side_m, turn = counter_clockwise ? 1.0 : -1.0;
  const Eigen::Rotation2Dd r(deg2rad(heading_deg));
  const std::array<Vector2d, 4> corners = {Vector2d(-a, -a * turn), Vector2d(a, -a * turn),
                                           Vector2d(a, a * turn), Vector2d(-a, a * turn)};
  Path p;
  for (int lap = 0; lap < laps; ++lap) {
    for (const Vector2d& q : corners) p.waypoints.push_back(centre + r * q);
  }
  p.waypoints.push_back(p.waypoints.front());
  return p;
}

Path diamond_path(const Vector2d& centre, double heading_deg, double side_m, bool counter_clockwise,
                  int laps) {
  return square_path(centre, heading_deg + (counter_clockwise ? 45.0 : -45.0), side_m,
                     counter_clockwise, laps);
}

Path random_walk_path(const Vector2d& min_xy, const Vector2d& max_xy, int legs,
                      std::mt19937_64& rng) {
  require(legs >= 1, "random_walk_path legs", "must be >= 1");
  require((max_xy - min_xy).minCoeff() > 0.2, "random_walk_path max_xy",
          "must exceed min_xy by more than 0.2 m on both axes");
  std::uniform_real_distribution<double> ux(min_xy.x(), max_xy.x()), uy(min_xy.y(), max_xy.y());
  const double min_leg = std::min(1.0, 0.4 * (max_xy - min_xy).norm());
  Path p;
  p.waypoints.emplace_back(ux(rng), uy(rng));
  auto acceptable = [&](const Vector2d& q) {
    const Vector2d& last = p.waypoints.back();
    if ((q - last).norm() < min_leg) return false;
    if (p.waypoints.size() < 2) return true;
    const Vector2d& before = p.waypoints[p.waypoints.size() - 2];
    return abs_diff_deg(yaw_of(q - last), yaw_of(last - before)) <= 150.0;
  };
  while (static_cast<int>(p.waypoints.size()) <= legs) {
    // A rectangle of at least 0.2 m always has acceptable points; draws are bounded anyway.
    Vector2d q(ux(rng), uy(rng));
    for (int attempt = 0; attempt < 1000 && !acceptable(q); ++attempt) q = {ux(rng), uy(rng)};
    p.waypoints.push_back(q);
  }
  return p;
}

}  // namespace orient::sim
