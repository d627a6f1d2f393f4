#include "orient/camera.hpp"

#include <gtest/gtest.h>

#include "orient/error.hpp"

namespace orient {
namespace {

TEST(PinholeCamera, BackProjectThenProject) {
  const PinholeCamera cam;
  const Eigen::Vector3d p = cam.back_project(100.0, 50.0, 2.0);
  EXPECT_NEAR(p.x(), (100.0 - 319.5) * 2.0 / 525.0, 1e-12);
  EXPECT_NEAR(p.z(), 2.0, 1e-12);
  const Eigen::Vector2d uv = cam.project(p);
  EXPECT_NEAR(uv.x(), 100.0, 1e-9);
  EXPECT_NEAR(uv.y(), 50.0, 1e-9);
}

TEST(PinholeCamera, ValidateNamesTheField) {
  PinholeCamera cam;
  cam.fx = 0.0;
  try {
    cam.validate();
    FAIL() << "zero focal length accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos);
  }
  cam = PinholeCamera{};
  cam.width = 0;
  EXPECT_THROW(cam.validate(), InvalidParams);
}

TEST(GroundFrame, LevelCameraMatchesTheContract) {
  const GroundFrame g{1.2, 0.0};
  // (x_c, y_c, z_c) in C is (x_c, z_c, h - y_c) in G.
  const Eigen::Vector3d p = g.to_ground({0.3, 0.2, 2.5});
  EXPECT_NEAR(p.x(), 0.3, 1e-12);
  EXPECT_NEAR(p.y(), 2.5, 1e-12);
  EXPECT_NEAR(p.z(), 1.0, 1e-12);
}

TEST(GroundFrame, PitchedDownCameraSeesTheFloorAhead) {
  const GroundFrame g{1.0, 45.0};
  // The optical axis hits the floor 1 m ahead when the camera looks down 45 degrees from 1 m.
  const Eigen::Vector3d hit = g.to_ground({0.0, 0.0, std::sqrt(2.0)});
  EXPECT_NEAR(hit.x(), 0.0, 1e-12);
  EXPECT_NEAR(hit.y(), 1.0, 1e-12);
  EXPECT_NEAR(hit.z(), 0.0, 1e-12);
  const Eigen::Vector3d back = g.to_camera(hit);
  EXPECT_NEAR(back.z(), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(g.ground_from_camera().linear().determinant(), 1.0, 1e-12);
}

TEST(Camera, ValidateRejectsBadValues) {
  Camera c;
  EXPECT_NO_THROW(c.validate());
  c.depth_scale = 0.0;
  EXPECT_THROW(c.validate(), InvalidParams);
  c = Camera{};
  c.ground.height_m = -1.0;
  EXPECT_THROW(c.validate(), InvalidParams);
  c = Camera{};
  c.ground.pitch_deg = 95.0;
  EXPECT_THROW(c.validate(), InvalidParams);
}

}  // namespace
}  // namespace orient
