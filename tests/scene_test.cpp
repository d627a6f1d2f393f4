#include "orient/sim/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <set>

#include "orient/error.hpp"
#include "orient/sim/render.hpp"

namespace orient::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

bool same_solids(const Solids& a, const Solids& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Primitive &p = a[i], &q = b[i];
    if (p.shape != q.shape || p.p0 != q.p0 || p.p1 != q.p1 || p.r0 != q.r0 || p.r1 != q.r1 ||
        p.axes != q.axes || p.material.colour_bgr != q.material.colour_bgr ||
        p.material.ir_albedo != q.material.ir_albedo || p.part != q.part)
      return false;
  }
  return true;
}

TEST(BuildScene, SameSeedSameScene) {
  for (const std::uint64_t seed : {1u, 2u, 77u}) {
    const Scene a = build_scene({}, seed), b = build_scene({}, seed);
    EXPECT_TRUE(same_solids(a.solids, b.solids)) << "seed " << seed;
    EXPECT_EQ(a.obstacles.size(), b.obstacles.size());
    EXPECT_TRUE(a.floor_m.isApprox(b.floor_m));
  }
}

TEST(BuildScene, SeedsGiveDifferentScenes) {
  std::set<std::size_t> sizes;
  std::set<double> depths;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene s = build_scene({}, seed);
    sizes.insert(s.solids.size());
    depths.insert(s.floor_m.max().y());
    EXPECT_FALSE(same_solids(s.solids, build_scene({}, seed + 100).solids));
  }
  EXPECT_GT(sizes.size(), 8u);
  EXPECT_EQ(depths.size(), 20u);
}

TEST(BuildScene, SolidsStandOnTheFloorWithPositiveExtents) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Scene s = build_scene({}, seed);
    ASSERT_FALSE(s.solids.empty());
    for (std::size_t i = 0; i < s.solids.size(); ++i) {
      const Primitive& p = s.solids[i];
      EXPECT_EQ(p.owner, 0);
      EXPECT_GE(p.part, static_cast<int>(SceneItem::floor));
      EXPECT_LE(p.part, static_cast<int>(SceneItem::whiteboard));
      EXPECT_GE(p.material.ir_albedo, 0.0f);
      EXPECT_LE(p.material.ir_albedo, 1.0f);
      if (p.shape == Shape::plane) {
        EXPECT_NEAR(p.axes.col(2).norm(), 1.0, 1e-12);
        continue;
      }
      if (p.shape == Shape::capsule) {
        EXPECT_GT(std::min(p.r0, p.r1), 0.0) << "seed " << seed << " solid " << i;
      } else {
        for (int k = 0; k < 3; ++k) EXPECT_GT(p.axes.col(k).norm(), 1e-4);
        EXPECT_GT(std::abs(p.axes.determinant()), 0.0);
      }
      EXPECT_GE(bounds(p).min().z(), -1e-9) << "seed " << seed << " solid " << i;
    }
  }
}

TEST(BuildScene, HasTheFloorAndWallsAndClutter) {
  int open = 0, doorways = 0, furnished = 0;
  std::set<int> items;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const Scene s = build_scene({}, seed);
    const auto count = [&](SceneItem item) {
      return std::count_if(s.solids.begin(), s.solids.end(),
                           [&](const Primitive& p) { return p.part == static_cast<int>(item); });
    };
    // The floor plane through z = 0 facing up.
    ASSERT_EQ(count(SceneItem::floor), 1);
    EXPECT_EQ(s.solids.front().shape, Shape::plane);
    EXPECT_NEAR(s.solids.front().p0.z(), 0.0, 1e-12);
    EXPECT_TRUE(s.solids.front().axes.col(2).isApprox(Vector3d::UnitZ()));
    open += s.ceiling_m == 0.0;
    doorways += count(SceneItem::doorway) > 0;
    furnished += count(SceneItem::table) + count(SceneItem::sofa) > 0;
    for (const Primitive& p : s.solids) items.insert(p.part);
  }
  EXPECT_GT(open, 2);
  EXPECT_LT(open, 25);
  EXPECT_GT(doorways, 15);
  EXPECT_GT(furnished, 20);
  EXPECT_EQ(items.size(), 13u);  // every kind of item appears somewhere
}

TEST(BuildScene, DarkSofasReflectLittleInfrared) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed)
    for (const Primitive& p : build_scene({}, seed).solids)
      if (p.part == static_cast<int>(SceneItem::sofa)) {
        EXPECT_LE(p.material.ir_albedo, 0.3f);
      }
}

TEST(BuildScene, ParamsChooseWhatAppears) {
  SceneParams p;
  p.open_probability = 0.0;
  p.doorway_probability = 0.0;
  p.furniture_probability = 1.0;
  p.table = p.cabinet = p.shelf = false;
  p.clutter = {Clutter::plant};
  p.min_clutter = p.max_clutter = 2;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = build_scene(p, seed);
    EXPECT_GT(s.ceiling_m, 0.0);
    std::set<int> items;
    for (const Primitive& q : s.solids) items.insert(q.part);
    EXPECT_EQ(items.count(static_cast<int>(SceneItem::doorway)), 0u);
    EXPECT_EQ(items.count(static_cast<int>(SceneItem::table)), 0u);
    EXPECT_EQ(items.count(static_cast<int>(SceneItem::coat_stand)), 0u);
    EXPECT_EQ(items.count(static_cast<int>(SceneItem::plant)), 1u);
    EXPECT_LE(s.obstacles.size(), 3u);  // a sofa and at most two plants
  }
}

TEST(BuildScene, WallsAreWithinTheRequestedDistances) {
  SceneParams p;
  p.open_probability = 0.0;
  p.back_wall_min_m = p.back_wall_max_m = 5.0;
  p.side_wall_min_m = 2.0;
  p.side_wall_max_m = 3.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = build_scene(p, seed);
    EXPECT_DOUBLE_EQ(s.floor_m.max().y(), 5.0);
    EXPECT_GE(-s.floor_m.min().x(), 2.0);
    EXPECT_LE(s.floor_m.max().x(), 3.0);
  }
}

TEST(BuildScene, WallsStandOutsideTheWalkArea) {
  SceneParams p;
  p.open_probability = 0.0;
  p.walk_area = {Vector2d(-1.6, 1.3), Vector2d(1.6, 4.5)};
  bool raised = false;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene s = build_scene(p, seed);
    EXPECT_GE(s.floor_m.max().y(), 4.5 + p.walk_margin_m) << "seed " << seed;
    EXPECT_LE(s.floor_m.min().x(), -1.6 - p.walk_margin_m) << "seed " << seed;
    EXPECT_GE(s.floor_m.max().x(), 1.6 + p.walk_margin_m) << "seed " << seed;
    EXPECT_LE(s.floor_m.max().y(), p.back_wall_max_m);
    // Without the area the same seed may put the back wall into it (3.5-8 m).
    SceneParams q = p;
    q.walk_area.setEmpty();
    raised |= build_scene(q, seed).floor_m.max().y() < 4.5;
  }
  EXPECT_TRUE(raised);
  p.walk_margin_m = -0.1;
  EXPECT_THROW(p.validate(), InvalidParams);
}

TEST(BuildScene, KeepsClearZonesAndTheCameraFree) {
  SceneParams p;
  p.furniture_probability = 1.0;
  p.min_clutter = p.max_clutter = 6;
  // A path straight ahead of the camera and a spot to its left.
  p.keep_clear = {{{0.0, 1.0}, {0.0, 6.0}, 0.6}, {{-1.2, 2.5}, {-1.2, 2.5}, 0.5}};
  for (std::uint64_t seed = 1; seed <= 25; ++seed) {
    const Scene s = build_scene(p, seed);
    for (const Footprint& f : s.obstacles) {
      EXPECT_GE(f.distance(Vector2d::Zero()), p.camera_clearance_m) << "seed " << seed;
      if (f.half_size_m.y() < 0.05) continue;  // a door leaf swings where it is hinged
      for (const ClearZone& z : p.keep_clear) EXPECT_GE(z.gap(f), 0.0) << "seed " << seed;
    }
    // Nothing bounded stands in the path's strip either (checked on the solids themselves).
    for (const Primitive& q : s.solids) {
      if (q.shape == Shape::plane || q.part == static_cast<int>(SceneItem::doorway)) continue;
      const Eigen::AlignedBox3d b = bounds(q);
      const bool in_strip =
          b.max().x() > -0.58 && b.min().x() < 0.58 && b.max().y() > 1.02 && b.min().y() < 5.98;
      EXPECT_FALSE(in_strip) << "seed " << seed << " part " << q.part;
    }
  }
}

TEST(Footprint, DistanceAndClearZoneGap) {
  const Footprint f{{1.0, 2.0}, {0.5, 0.25}, 90.0};  // 0.5 m across y, 1.0 m along it
  EXPECT_DOUBLE_EQ(f.distance({1.0, 2.0}), 0.0);
  EXPECT_NEAR(f.distance({1.0, 3.0}), 0.5, 1e-12);
  EXPECT_NEAR(f.distance({2.0, 2.0}), 0.75, 1e-12);
  const ClearZone crossing{{0.0, 2.0}, {3.0, 2.0}, 0.1};
  EXPECT_LT(crossing.gap(f), 0.0);
  const ClearZone beside{{0.0, 3.0}, {3.0, 3.0}, 0.2};
  EXPECT_NEAR(beside.gap(f), 0.3, 1e-12);
  const ClearZone disc{{1.0, 3.0}, {1.0, 3.0}, 0.6};
  EXPECT_NEAR(disc.gap(f), -0.1, 1e-12);
}

TEST(Scene, FreePositionsAreAwayFromObstaclesAndWalls) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = build_scene({}, seed);
    const std::vector<Vector2d> free = s.free_positions(0.25, 0.35);
    ASSERT_FALSE(free.empty()) << "seed " << seed;
    for (const Vector2d& p : free) {
      EXPECT_TRUE(s.is_free(p, 0.35));
      EXPECT_GE(p.x(), s.floor_m.min().x() + 0.35);
      EXPECT_LE(p.y(), s.floor_m.max().y() - 0.35);
      for (const Footprint& f : s.obstacles) EXPECT_GE(f.distance(p), 0.35);
    }
    // Obstacle centres are never free.
    for (const Footprint& f : s.obstacles) EXPECT_FALSE(s.is_free(f.centre_m, 0.01));
  }
  EXPECT_THROW(build_scene({}, 1).free_positions(0.0, 0.3), std::invalid_argument);
}

TEST(Scene, RendersFromTheExpectedCamera) {
  // From a level camera 1.2 m above W's origin looking along +y, a scene fills the image.
  GroundFrame ground;
  ground.height_m = 1.2;
  const RenderedFrame f = Renderer::create()->render(build_scene({}, 3).solids, PinholeCamera{},
                                                     ground.ground_from_camera());
  EXPECT_GT(cv::countNonZero(f.depth_m), 640 * 480 * 9 / 10);
}

TEST(SceneParamsTest, ValidateNamesTheField) {
  SceneParams p;
  p.back_wall_min_m = 9.0;
  try {
    build_scene(p, 1);
    FAIL() << "no throw";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("back_wall"), std::string::npos);
  }
  p = {};
  p.doorway_probability = 1.5;
  EXPECT_THROW(build_scene(p, 1), InvalidParams);
  p = {};
  p.min_clutter = 3;
  p.max_clutter = 2;
  EXPECT_THROW(build_scene(p, 1), InvalidParams);
  p = {};
  p.keep_clear = {{{0, 0}, {1, 1}, -0.5}};
  EXPECT_THROW(build_scene(p, 1), InvalidParams);
  p = {};
  p.wall_colours_bgr.clear();
  EXPECT_THROW(build_scene(p, 1), InvalidParams);
}

}  // namespace
}  // namespace orient::sim
