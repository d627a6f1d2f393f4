#pragma once
// Randomised rooms to put simulated people in: floor, walls (some with a doorway, some far away),
// furniture and person-sized clutter that is not a person, as Solids in the world frame W
// (z up, floor at z = 0, metres), with the free floor where people may stand.

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core/matx.hpp>
#include <vector>

#include "orient/sim/primitives.hpp"

namespace orient::sim {

/// What a scene solid belongs to: the scene sets Primitive::part = static_cast<int>(item) (and
/// Primitive::owner = 0) on every solid it builds.
enum class SceneItem : std::uint8_t {
  floor = 1,
  wall,
  ceiling,
  doorway,  ///< the wall pieces, lintel and casing around a door opening, and the door leaf
  table,
  sofa,
  cabinet,
  shelf,
  coat_stand,  ///< pole, feet, hooks and, often, a coat hanging from a hook
  chair,
  plant,  ///< pot, stem and foliage blobs
  floor_lamp,
  whiteboard,
};

/// The person-sized objects that are not people.
enum class Clutter : std::uint8_t { coat_stand, chair, plant, floor_lamp, whiteboard };

/// An oriented rectangle on the floor (x, y in W, metres): where something stands.
struct Footprint {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_size_m = Eigen::Vector2d::Constant(0.5);  ///< along its own x and y axes
  double yaw_deg = 0.0;  ///< its x axis, counter-clockwise from W's +x
  /// Distance from `p_m` to the rectangle, 0 inside it.
  double distance(const Eigen::Vector2d& p_m) const;
};

/// A strip of floor kept free of furniture and clutter: the points within radius_m of the segment
/// a_m-b_m (a disc when a_m == b_m), e.g. a person's walking path.
struct ClearZone {
  Eigen::Vector2d a_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d b_m = Eigen::Vector2d::Zero();
  double radius_m = 0.5;
  /// Distance from the footprint to the zone's segment minus radius_m (<= 0: they overlap).
  double gap(const Footprint& f) const;
};

/// How rooms are drawn. The camera is expected above W's origin looking along +y (as in a ground
/// frame G), so "ahead" is +y; distances are from W's origin. Ranges are [min, max] in metres.
struct SceneParams {
  double back_wall_min_m = 3.5, back_wall_max_m = 8.0;  ///< wall ahead, at y = distance
  double side_wall_min_m = 1.8, side_wall_max_m = 4.5;  ///< each side wall, at x = -d and x = +d
  double rear_wall_min_m = 0.5, rear_wall_max_m = 3.0;  ///< wall behind the camera, y = -d
  double ceiling_min_m = 2.5, ceiling_max_m = 3.2;      ///< ceiling height (closed rooms)
  /// Chance that the scene is an open hall instead: walls open_wall_min_m..max_m away, no ceiling.
  double open_probability = 0.15;
  double open_wall_min_m = 10.0, open_wall_max_m = 25.0;
  /// Chance of a doorway (opening with lintel and casing, often an open door, and another room's
  /// wall beyond it) in the back or a side wall of a closed room.
  double doorway_probability = 0.6;

  /// Each of table, sofa, cabinet and shelf appears with this chance, against a wall.
  double furniture_probability = 0.6;
  bool table = true, sofa = true, cabinet = true, shelf = true;  ///< which furniture may appear
  int min_clutter = 1, max_clutter = 4;  ///< number of clutter objects, drawn uniformly
  /// Which clutter may appear (each object picks one of these); empty = no clutter.
  std::vector<Clutter> clutter = {Clutter::coat_stand, Clutter::chair, Clutter::plant,
                                  Clutter::floor_lamp, Clutter::whiteboard};

  /// Floor kept free of furniture and clutter (paths, where people will stand).
  std::vector<ClearZone> keep_clear;
  /// Floor where people walk (x, y in W; empty = no constraint): each wall's range is raised so
  /// that the wall stands at least walk_margin_m outside it, so nobody walks into a wall.
  Eigen::AlignedBox2d walk_area;
  double walk_margin_m = 0.3;  ///< a body's half depth, with room to spare
  /// Nothing stands within this distance of W's origin (below the camera).
  double camera_clearance_m = 1.2;

  /// Colours the walls and the floor are drawn from (each jittered a little).
  std::vector<cv::Vec3b> wall_colours_bgr = {{225, 230, 235}, {190, 215, 230}, {200, 200, 200},
                                             {215, 225, 210}, {170, 190, 215}, {230, 220, 200}};
  std::vector<cv::Vec3b> floor_colours_bgr = {{60, 100, 150}, {90, 120, 140},  {110, 110, 110},
                                              {50, 70, 90},   {140, 150, 160}, {40, 60, 110}};

  /// Throws InvalidParams naming the field (a range with min > max or non-positive, a chance
  /// outside [0, 1], negative counts, a clear zone with negative radius, empty palettes).
  void validate() const;
};

/// A room: its solids and where people may stand.
struct Scene {
  Solids solids;                     ///< in W, owner 0, part = SceneItem
  Eigen::AlignedBox2d floor_m;       ///< floor inside the walls (x, y in W)
  std::vector<Footprint> obstacles;  ///< footprints of everything standing on the floor
  double ceiling_m = 0.0;            ///< ceiling height, 0 = none (open hall)

  /// True when a person needing radius clearance_m can stand at xy_m: that far inside the walls
  /// and from every obstacle.
  bool is_free(const Eigen::Vector2d& xy_m, double clearance_m) const;
  /// The free points (is_free) of a grid of spacing_m over floor_m, row by row from its min
  /// corner: candidates callers pick people's positions from.
  std::vector<Eigen::Vector2d> free_positions(double spacing_m, double clearance_m) const;
};

/// Builds the room for `seed`: a deterministic function of (params, seed) on every platform
/// (std::mt19937_64 seeded with `seed`; no global random state). Throws InvalidParams.
Scene build_scene(const SceneParams& params, std::uint64_t seed);

}  // namespace orient::sim
