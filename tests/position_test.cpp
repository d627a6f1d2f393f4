#include "orient/position.hpp"

#include <gtest/gtest.h>

#include "orient/error.hpp"
#include "support/synthetic_depth.hpp"

namespace orient {
namespace {

constexpr double kTorsoCentreM = (0.9 + 1.42) / 2.0;  // the synthetic torso's volume centre

synth::Rendered person_at(double x, double y, double alpha, const Camera& cam,
                          const synth::Noise& noise = {}, double wall_m = 0.0) {
  synth::Scene s;
  synth::add_floor(s);
  if (wall_m > 0.0) synth::add_wall(s, wall_m);
  synth::add_person(s, x, y, alpha);
  return synth::render(s, cam, noise);
}

// The test body's torso cross-section (support/synthetic_depth.hpp: an elliptic cylinder with the
// upper arms); the defaults are fitted to the simulator's clothed bodies and detector boxes.
PositionParams test_body() {
  PositionParams p;
  p.body_half_width_m = 0.25;
  p.body_half_depth_m = 0.1;
  return p;
}

std::optional<Eigen::Vector3d> locate(const synth::Rendered& r, const Camera& cam) {
  return estimate_position(r.frame, cam, r.persons[0], test_body());
}

double floor_error(const Eigen::Vector3d& p, double x, double y) {
  return std::hypot(p.x() - x, p.y() - y);
}

TEST(EstimatePosition, Table7PositionWithHolesAndAWallBehind) {
  const Camera cam = synth::camera(640, 480);
  synth::Noise noise;
  noise.hole_fraction = 0.3;
  noise.seed = 3;
  const synth::Rendered r = person_at(0.5, 2.0, 0.0, cam, noise, 2.6);
  const auto p = locate(r, cam);
  ASSERT_TRUE(p);
  EXPECT_LT(floor_error(*p, 0.5, 2.0), 0.03) << p->transpose();
  EXPECT_NEAR(p->z(), kTorsoCentreM, 0.05);
}

TEST(EstimatePosition, TheTable7GridFacingTheCamera) {
  const Camera cam = synth::camera(640, 480);
  const double grid[][2] = {{0, 1.5},    {0, 2},    {0, 2.5}, {0, 3}, {0.5, 2},
                            {0.5, 2.5},  {0.5, 3},  {1, 2.5}, {1, 3}, {-0.5, 2},
                            {-0.5, 2.5}, {-0.5, 3}, {-1, 3}};
  for (const auto& g : grid) {
    const synth::Rendered r = person_at(g[0], g[1], 0.0, cam, {}, 4.5);
    const auto p = locate(r, cam);
    ASSERT_TRUE(p) << g[0] << ", " << g[1];
    EXPECT_LT(floor_error(*p, g[0], g[1]), 0.03) << g[0] << ", " << g[1] << ": " << p->transpose();
  }
}

TEST(EstimatePosition, TurnedPeopleAndNoiseStayWithinAFewCentimetres) {
  const Camera cam = synth::camera(640, 480);
  synth::Noise noise;
  noise.sigma_m = 0.01;
  for (double alpha : {-30.0, 30.0, 180.0}) {
    const synth::Rendered r = person_at(-0.4, 2.5, alpha, cam, noise, 3.5);
    const auto p = locate(r, cam);
    ASSERT_TRUE(p);
    EXPECT_LT(floor_error(*p, -0.4, 2.5), 0.05) << alpha << ": " << p->transpose();
  }
}

TEST(EstimatePosition, APitchedHigherCameraGivesTheSamePosition) {
  const Camera cam = synth::camera(640, 480, 1.6, 20.0);
  const synth::Rendered r = person_at(0.5, 2.0, 0.0, cam, {}, 3.0);
  const auto p = locate(r, cam);
  ASSERT_TRUE(p);
  EXPECT_LT(floor_error(*p, 0.5, 2.0), 0.03) << p->transpose();
  EXPECT_NEAR(p->z(), kTorsoCentreM, 0.08);
}

TEST(TorsoSurfaceDepth, IgnoresTheBackgroundAndStrayNearPixels) {
  const Camera cam = synth::camera();
  synth::Rendered r = person_at(0.0, 2.0, 0.0, cam, {}, 2.45);
  // A few spikes 1 m in front of the chest (flying pixels).
  const Box b = r.persons[0];
  for (int k = 0; k < 5; ++k)
    r.frame.depth.at<std::uint16_t>(static_cast<int>(b.y + 0.6 * b.h),
                                    static_cast<int>(b.x + 0.4 * b.w) + k) = 1000;
  const auto z = torso_surface_depth_m(r.frame, cam, b);
  ASSERT_TRUE(z);
  EXPECT_NEAR(*z, 2.0 - 0.11, 0.02);  // the chest's surface, neither the spikes nor the wall
}

TEST(TorsoSurfaceDepth, IsEmptyWithoutValidDepth) {
  const Camera cam = synth::camera();
  DepthFrame zeros;
  zeros.depth = cv::Mat(cam.pinhole.height, cam.pinhole.width, CV_16UC1, cv::Scalar(0));
  EXPECT_FALSE(torso_surface_depth_m(zeros, cam, Box{100, 50, 60, 100}));
  EXPECT_FALSE(estimate_position(zeros, cam, Box{100, 50, 60, 100}));
  const synth::Rendered r = person_at(0.0, 2.0, 0.0, cam);
  EXPECT_FALSE(estimate_position(r.frame, cam, Box{}));
  EXPECT_FALSE(estimate_position(r.frame, cam, Box{-500, -500, 50, 50}));  // outside the image
  EXPECT_THROW(estimate_position(DepthFrame{}, cam, Box{1, 1, 5, 5}), BadInput);
}

TEST(TorsoCentreG, BackProjectsTheTorsoCentrePixelAndStepsBehindTheSurface) {
  Camera cam = synth::camera(640, 480, 1.2, 0.0);
  cam.pinhole = {640, 480, 500.0, 500.0, 319.5, 239.5};
  PositionParams p;
  p.torso_centre_rel = 0.5;
  // A box as wide as a frontal upper body (0.6 m at 2 m) whose centre pixel is the principal
  // point: the ray is the optical axis and the step is the chest-to-axis half depth.
  const Box b = Box::from_center(320.0, 240.0, 150.0, 200.0);
  const Eigen::Vector3d g = torso_centre_g(b, 2.0, cam, p);
  EXPECT_NEAR(g.x(), 0.0, 1e-9);
  EXPECT_NEAR(g.y(), 2.0 + p.body_half_depth_m, 1e-9);
  EXPECT_NEAR(g.z(), 1.2, 1e-9);
  // Off axis the step is horizontal, straight away from the camera.
  const Box off = Box::from_center(520.0, 100.0, 150.0, 200.0);
  const Eigen::Vector3d h = torso_centre_g(off, 2.0, cam, p);
  const Eigen::Vector3d surface = cam.ground.to_ground(cam.pinhole.back_project(519.5, 99.5, 2.0));
  EXPECT_NEAR(h.z(), surface.z(), 1e-12);
  EXPECT_NEAR(h.head<2>().normalized().dot(surface.head<2>().normalized()), 1.0, 1e-12);
  EXPECT_NEAR((h - surface).norm(), p.body_half_depth_m, 1e-9);
  EXPECT_THROW(torso_centre_g(b, 0.0, cam, p), InvalidParams);
}

TEST(TorsoCentreG, ANarrowerBoxIsABodySeenFromTheSideAndDeeper) {
  Camera cam = synth::camera(640, 480, 1.2, 0.0);
  cam.pinhole = {640, 480, 500.0, 500.0, 319.5, 239.5};
  PositionParams p;
  p.torso_centre_rel = 0.5;  // the centre pixel is the principal point
  const double a = p.body_half_width_m, b = p.body_half_depth_m;
  const auto step = [&](double width_m) {
    const Box box = Box::from_center(320.0, 240.0, width_m * 500.0 / 2.0, 200.0);
    return torso_centre_g(box, 2.0, cam, p).y() - 2.0;
  };
  EXPECT_NEAR(step(2 * b), a, 1e-9);  // side-on: the body is as deep as it is wide frontally
  EXPECT_NEAR(step(2 * a), b, 1e-9);  // facing the camera
  const double w = 0.18;              // in between: the ellipse's W^2 + D^2 = a^2 + b^2
  EXPECT_NEAR(step(2 * w), std::sqrt(a * a + b * b - w * w), 1e-9);
  // At the image border the width is not the body's: back to the frontal depth.
  const Box cut{0.0, 140.0, 2 * b * 500.0 / 2.0, 200.0};
  const Eigen::Vector3d surface = cam.ground.to_ground(
      cam.pinhole.back_project(cut.cx() - 0.5, cut.y + 0.5 * cut.h - 0.5, 2.0));
  EXPECT_NEAR((torso_centre_g(cut, 2.0, cam, p) - surface).norm(), b, 1e-9);
}

TEST(EstimatePosition, SideOnPeopleAreNotPulledForwardByTheirArm) {
  const Camera cam = synth::camera(640, 480);
  for (double alpha : {90.0, -90.0, 60.0, 120.0}) {
    const synth::Rendered r = person_at(0.3, 2.5, alpha, cam, {}, 3.5);
    const auto p = locate(r, cam);
    ASSERT_TRUE(p);
    EXPECT_LT(floor_error(*p, 0.3, 2.5), 0.05) << alpha << ": " << p->transpose();
  }
}

TEST(PositionParams, ValidateNamesTheField) {
  PositionParams p;
  p.torso_top_rel = 0.9;  // below torso_bottom_rel
  try {
    p.validate();
    FAIL() << "an empty torso region was accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("torso_top_rel"), std::string::npos);
  }
  p = PositionParams{};
  p.background_margin_m = -1.0;
  EXPECT_THROW(p.validate(), InvalidParams);
  p = PositionParams{};
  p.min_valid_pixels = 0;
  EXPECT_THROW(p.validate(), InvalidParams);
}

}  // namespace
}  // namespace orient
