#pragma once
// Behaviours: how a simulated person moves over time. Each is an immutable value built from a
// Subject, its parameters and a seed; sample(t) is a pure function of t, so frames can be
// rendered in any order and from several threads.
//
// Conventions: W frame, z up, metres, seconds, degrees. Yaw psi is counter-clockwise from W's +x
// (docs/formats.md); BodyState::yaw_deg is the pelvis/feet heading, the chest adds the spine
// twist (facing_direction() in body.hpp gives the chest's facing, the orientation label).
//
// Legs are solved from planned footholds: a stance foot stays where it was put down (it rolls
// heel-to-toe but does not slide), the swing foot travels to the next foothold, and the pelvis
// bobs and sways over them; arms counter-swing and the chest counter-twists.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "orient/sim/body.hpp"

namespace orient::sim {

/// Static body gestures (ids of labels.jsonl's "gesture"); 0 = neutral standing.
enum class Gesture : int {
  neutral = 0,
  arms_up = 1,  ///< both arms straight up
  t_pose,       ///< both arms straight out to the sides
  hands_on_hips,
  raise_left_arm,  ///< the person's left arm up
  raise_right_arm,
  point_left,  ///< left arm pointing out to the left-front, head turned that way
  point_right,
  arms_crossed,  ///< forearms folded in front of the chest
  wave,          ///< right hand raised beside the head, forearm waving side to side
  hands_on_head,
};
inline constexpr int kNumGestures = 10;  ///< ids 1..10

/// "neutral", "arms_up", ... for ids 0..10; throws orient::InvalidParams otherwise.
const char* gesture_name(int id);

/// The pose of gesture `id` (0..10) for this subject: the arms (and head for pointing) from a
/// table, each angle varied by a few degrees from `seed` so no two people hold it identically;
/// legs and spine at rest. The wave's forearm is shown mid-swing. Throws InvalidParams for bad ids.
Pose gesture_pose(const Subject& subject, int id, std::uint64_t seed);

/// One instant of a behaviour, with its ground truth.
struct MotionSample {
  BodyState state;
  bool walking = false;  ///< the person is travelling (path speed above 5 cm/s)
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();  ///< floor velocity of the path, W
  std::optional<int> gesture;  ///< gesture id held (0 = neutral) while standing; empty otherwise
};

/// A person's motion. Before its start and after its end a behaviour holds still, standing.
class Behaviour {
 public:
  virtual ~Behaviour() = default;
  virtual MotionSample sample(double t_s) const = 0;
  /// When the motion is over (path walked, turn done, or the standing time asked for).
  virtual double duration_s() const = 0;

  BodyState state(double t_s) const { return sample(t_s).state; }
  bool walking(double t_s) const { return sample(t_s).walking; }
  Eigen::Vector2d velocity(double t_s) const { return sample(t_s).velocity_mps; }
  std::optional<int> gesture(double t_s) const { return sample(t_s).gesture; }

 protected:
  Behaviour() = default;
};

/// Standing on one spot: postural sway of a few cm (the feet stay put), a weight shift onto one
/// leg, small drifting arm and head motion, optionally holding a gesture.
struct StandingParams {
  Eigen::Vector2d floor_xy = Eigen::Vector2d::Zero();
  double yaw_deg = 0.0;  ///< pelvis heading psi
  int gesture = 0;       ///< 0 = neutral, 1..10 = a Gesture
  double duration_s = 10.0;
  double sway_scale = 1.0;  ///< 0 = perfectly still .. 2 = unsteady
  std::uint64_t seed = 0;
  void validate() const;  ///< throws InvalidParams naming the field
};
std::unique_ptr<Behaviour> make_standing(const Subject& subject, const StandingParams& params);

/// Turning on the spot with small steps: the heading goes from start_yaw_deg by turn_deg
/// (signed, + = counter-clockwise, may exceed 180) at about rate_deg_s, smoothly.
struct TurningParams {
  Eigen::Vector2d floor_xy = Eigen::Vector2d::Zero();
  double start_yaw_deg = 0.0;
  double turn_deg = 90.0;
  double rate_deg_s = 90.0;  ///< mean turning rate, 20..360
  double start_s = 0.5;      ///< stands still before
  std::uint64_t seed = 0;
  void validate() const;
};
std::unique_ptr<Behaviour> make_turning(const Subject& subject, const TurningParams& params);

/// A floor path in W, walked from the first waypoint to the last. Corners are rounded: the person
/// cuts them on an arc, slows down, and turns over ~0.5-1 s, the body a little (12 cm of path)
/// ahead of the walking direction as people look into a turn.
struct Path {
  std::vector<Eigen::Vector2d> waypoints;
};
Path straight_path(const Eigen::Vector2d& from, const Eigen::Vector2d& to);
/// The 000 document's square: side_m sides around `centre`, starting at a corner and walking the
/// first side along heading_deg (world yaw), turning left (counter-clockwise) or right at each
/// corner, `laps` times round, ending where it started.
Path square_path(const Eigen::Vector2d& centre, double heading_deg, double side_m = 2.0,
                 bool counter_clockwise = true, int laps = 1);
/// The diamond: the same square turned by 45 degrees, so its corners lie on the heading axis and
/// across it and every side runs at 45 degrees to heading_deg.
Path diamond_path(const Eigen::Vector2d& centre, double heading_deg, double side_m = 2.0,
                  bool counter_clockwise = true, int laps = 1);
/// A random walk inside the rectangle [min_xy, max_xy]: `legs` straight legs of at least 1 m (or
/// 40 % of the rectangle's diagonal if smaller) with turns of at most 150 degrees.
Path random_walk_path(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, int legs,
                      std::mt19937_64& rng);

enum class WalkMode : std::uint8_t {
  forward,     ///< facing the way of travel
  backward,    ///< back first: facing opposite to the travel
  side_left,   ///< side-stepping toward the person's left: facing 90 degrees right of the travel
  side_right,  ///< side-stepping toward the person's right: facing 90 degrees left of the travel
};

struct WalkParams {
  double speed_mps = 1.1;  ///< cruising speed: 0.5..1.6 forward, 0.2..0.8 other modes
  WalkMode mode = WalkMode::forward;
  double start_s = 0.0;                ///< stands at the first waypoint before
  double corner_radius_m = 0.3;        ///< arc the corners are cut on (shrunk on short legs)
  double max_turn_rate_deg_s = 150.0;  ///< corner speed is limited so the heading turns no faster
  double accel_mps2 = 0.8;             ///< speeding up and slowing down (start, corners, stop)
  std::uint64_t seed = 0;              ///< gait variation: cadence, arm swing, stance width
  void validate() const;
};
/// Walks `path` (>= 2 distinct waypoints); throws InvalidParams for a bad path or parameters.
/// Cadence and stride follow the speed (stride = 2.3 l (v^2 / g l)^0.3, l = hip height).
std::unique_ptr<Behaviour> make_walk(const Subject& subject, const Path& path,
                                     const WalkParams& params);

}  // namespace orient::sim
