#include "orient/sim/render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <random>
#include <stdexcept>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Pixel (320, 240) looks straight down the optical axis.
PinholeCamera centred_camera() { return {640, 480, 500.0, 500.0, 320.0, 240.0}; }

// With the identity pose W = C: x right, y down, z ahead.
const Eigen::Isometry3d kCameraAtOrigin = Eigen::Isometry3d::Identity();

Primitive sphere(const Vector3d& c, double r, int owner = 0) {
  Primitive p;
  p.shape = Shape::ellipsoid;
  p.p0 = c;
  p.axes = Matrix3d::Identity() * r;
  p.owner = owner;
  return p;
}
Primitive ellipsoid(const Vector3d& c, const Matrix3d& rot, const Vector3d& half) {
  Primitive p;
  p.shape = Shape::ellipsoid;
  p.p0 = c;
  p.axes = rot * half.asDiagonal();
  return p;
}
Primitive box(const Vector3d& c, const Matrix3d& rot, const Vector3d& half) {
  Primitive p = ellipsoid(c, rot, half);
  p.shape = Shape::box;
  return p;
}
Primitive capsule(const Vector3d& a, const Vector3d& b, double ra, double rb) {
  Primitive p;
  p.shape = Shape::capsule;
  p.p0 = a;
  p.p1 = b;
  p.r0 = ra;
  p.r1 = rb;
  return p;
}
Primitive plane(const Vector3d& point, const Vector3d& normal) {
  Primitive p;
  p.shape = Shape::plane;
  p.p0 = point;
  p.axes.col(2) = normal.normalized();
  p.axes.col(0) = normal.unitOrthogonal();
  p.axes.col(1) = p.axes.col(2).cross(p.axes.col(0));
  return p;
}
Matrix3d rotation(double deg, const Vector3d& axis) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

float centre_depth(const Solids& solids, const PinholeCamera& cam = centred_camera()) {
  return Renderer::create()->render(solids, cam, kCameraAtOrigin).depth_m.at<float>(240, 320);
}

TEST(RenderDepth, SphereCentreIsAnalytic) {
  EXPECT_NEAR(centre_depth({sphere({0, 0, 3.0}, 0.4)}), 2.6, 1e-6);
}

TEST(RenderDepth, RotatedEllipsoidCentreIsAnalytic) {
  // Turned about the optical axis, the semi-axis along it stays 0.25.
  EXPECT_NEAR(
      centre_depth({ellipsoid({0, 0, 2.0}, rotation(35, Vector3d::UnitZ()), {0.3, 0.1, 0.25})}),
      1.75, 1e-6);
}

TEST(RenderDepth, BoxCentreIsAnalyticFaceOnAndEdgeOn) {
  EXPECT_NEAR(centre_depth({box({0, 0, 2.5}, Matrix3d::Identity(), {0.3, 0.2, 0.1})}), 2.4, 1e-6);
  // Turned 45 degrees about the vertical: the ray meets the edge at sqrt(2) * half width.
  EXPECT_NEAR(centre_depth({box({0, 0, 2.5}, rotation(45, Vector3d::UnitY()), {0.2, 0.3, 0.2})}),
              2.5 - 0.2 * std::sqrt(2.0), 1e-6);
}

TEST(RenderDepth, CapsuleCentreIsAnalytic) {
  // Across the axis with equal radii: the cylinder's front line.
  EXPECT_NEAR(centre_depth({capsule({-0.5, 0, 2.0}, {0.5, 0, 2.0}, 0.1, 0.1)}), 1.9, 1e-6);
  // End on: the nearer sphere.
  EXPECT_NEAR(centre_depth({capsule({0, 0, 2.0}, {0, 0, 2.6}, 0.12, 0.05)}), 1.88, 1e-6);
  // Across the axis with radii 0.12 and 0.06 over 0.6 m: the slanted wall between the tangent
  // circles, q cos(phi) + h sin(phi) = r0 with sin(phi) = (r0 - r1) / L, at h = 0.3.
  const double sin_phi = 0.06 / 0.6, cos_phi = std::sqrt(1.0 - sin_phi * sin_phi);
  const double q = (0.12 - 0.3 * sin_phi) / cos_phi;
  EXPECT_NEAR(centre_depth({capsule({-0.3, 0, 2.0}, {0.3, 0, 2.0}, 0.12, 0.06)}), 2.0 - q, 1e-6);
}

TEST(RenderDepth, OneSphereInsideTheOtherIsTheBigSphere) {
  EXPECT_NEAR(centre_depth({capsule({0, 0, 2.0}, {0.05, 0, 2.0}, 0.3, 0.1)}), 1.7, 1e-6);
}

TEST(RenderDepth, TiltedPlaneCentreIsAnalytic) {
  EXPECT_NEAR(centre_depth({plane({0, 0, 4.0}, Vector3d(0.3, -0.5, -1.0))}), 4.0, 1e-6);
}

TEST(RenderDepth, DepthIsZAlongTheAxisNotRayLength) {
  const PinholeCamera cam = centred_camera();
  const RenderedFrame f =
      Renderer::create()->render({plane({0, 0, 3.0}, -Vector3d::UnitZ())}, cam, kCameraAtOrigin);
  double lo = 0, hi = 0;
  cv::minMaxLoc(f.depth_m, &lo, &hi);
  EXPECT_NEAR(lo, 3.0, 1e-6);
  EXPECT_NEAR(hi, 3.0, 1e-6);
  // Off axis on a sphere: the depth is the hit's z, the ray length times the ray's z.
  const Primitive s = sphere({0.6, -0.3, 2.5}, 0.3);
  const float d = Renderer::create()->render({s}, cam, kCameraAtOrigin).depth_m.at<float>(190, 430);
  const Vector3d ray = Vector3d((430 - 320) / 500.0, (190 - 240) / 500.0, 1.0).normalized();
  const auto hit = intersect(s, Vector3d::Zero(), ray);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(d, hit->t * ray.z(), 1e-6);
  EXPECT_GT(hit->t - d, 0.01);
}

TEST(RenderDepth, PosedCameraSeesSphereAtItsDistance) {
  // A level camera 1.2 m above W's origin looking along +y (z up).
  GroundFrame ground;
  ground.height_m = 1.2;
  const RenderedFrame f = Renderer::create()->render({sphere({0, 3.0, 1.2}, 0.25)},
                                                     centred_camera(), ground.ground_from_camera());
  EXPECT_NEAR(f.depth_m.at<float>(240, 320), 2.75, 1e-6);
  // Up in W is up in the image: the floor-side pixel below the sphere is empty.
  EXPECT_EQ(f.depth_m.at<float>(240 + 60, 320), 0.0f);
  EXPECT_GT(f.depth_m.at<float>(240 - 30, 320), 0.0f);
}

// Inside tests written independently of the renderer's intersection code.
double inside_value(const Primitive& p, const Vector3d& x) {
  switch (p.shape) {
    case Shape::ellipsoid:
      return (p.axes.inverse() * (x - p.p0)).norm() - 1.0;
    case Shape::box:
      return (p.axes.inverse() * (x - p.p0)).cwiseAbs().maxCoeff() - 1.0;
    case Shape::capsule: {
      // The hull of two balls is the union of the balls interpolating them, c(s) and r(s); the
      // gap |x - c(s)| - r(s) is convex in s, least where the axial offset x_a from c(s) and the
      // radial distance q satisfy x_a L = (r0 - r1) |(x_a, q)|.
      const Vector3d axis = p.p1 - p.p0;
      const double len = axis.norm(), h = (x - p.p0).dot(axis) / len;
      const double q = std::sqrt(std::max(0.0, (x - p.p0).squaredNorm() - h * h));
      const double rr = p.r0 - p.r1;
      const double s = std::clamp((h - rr * q / std::sqrt(len * len - rr * rr)) / len, 0.0, 1.0);
      return (x - (p.p0 + s * axis)).norm() - (p.r0 + s * (p.r1 - p.r0));
    }
    case Shape::plane:
      break;
  }
  return p.axes.col(2).dot(x - p.p0);
}

// Every hit lies on the surface with no inside point before it along its ray; every miss has no
// inside point along its ray. Rays are sampled where they cross a bounding sphere (c, radius).
void expect_matches_reference(const Primitive& p, const Vector3d& c, double radius,
                              double tolerance) {
  const PinholeCamera cam = centred_camera();
  const RenderedFrame f = Renderer::create()->render({p}, cam, kCameraAtOrigin);
  int hits = 0, misses = 0;
  for (int v = 0; v < cam.height; v += 6)
    for (int u = 0; u < cam.width; u += 6) {
      const Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const double depth = f.depth_m.at<float>(v, u);
      // |t ray - c| = radius
      const double a = ray.squaredNorm(), b = ray.dot(c),
                   disc = b * b - a * (c.squaredNorm() - radius * radius);
      if (disc < 0.0) {
        EXPECT_EQ(depth, 0.0) << "pixel " << u << "," << v;
        continue;
      }
      const double t0 = (b - std::sqrt(disc)) / a, t1 = (b + std::sqrt(disc)) / a;
      const double end = depth > 0 ? depth - 2e-4 : t1;
      for (double t = t0; t < end; t += 5e-4)
        ASSERT_GT(inside_value(p, t * ray), 0.0) << "pixel " << u << "," << v << " t " << t;
      if (depth > 0) {
        ++hits;
        EXPECT_NEAR(inside_value(p, depth * ray), 0.0, tolerance) << "pixel " << u << "," << v;
      } else {
        ++misses;
      }
    }
  EXPECT_GT(hits, 50);
  EXPECT_GT(misses, 10);  // rays through the bounding sphere that pass the solid
}

TEST(RenderDepth, EllipsoidMatchesIndependentReference) {
  expect_matches_reference(
      ellipsoid({0.1, -0.05, 2.0}, rotation(40, Vector3d(1, 2, 3)), {0.35, 0.12, 0.2}),
      {0.1, -0.05, 2.0}, 0.36, 1e-5);
}

TEST(RenderDepth, BoxMatchesIndependentReference) {
  expect_matches_reference(
      box({-0.1, 0.05, 2.2}, rotation(50, Vector3d(-1, 3, 1)), {0.3, 0.1, 0.2}), {-0.1, 0.05, 2.2},
      0.38, 1e-5);
}

TEST(RenderDepth, RoundConeMatchesIndependentReference) {
  const Primitive a = capsule({-0.3, -0.2, 1.9}, {0.25, 0.15, 2.4}, 0.16, 0.07);
  expect_matches_reference(a, (a.p0 + a.p1) / 2, (a.p1 - a.p0).norm() / 2 + 0.161, 1e-6);
  const Primitive b = capsule({0.1, -0.4, 2.5}, {-0.1, 0.3, 1.8}, 0.05, 0.12);
  expect_matches_reference(b, (b.p0 + b.p1) / 2, (b.p1 - b.p0).norm() / 2 + 0.121, 1e-6);
}

TEST(RenderBuffers, NearerSolidWinsWhateverTheOrder) {
  const Primitive near = sphere({0, 0, 2.0}, 0.3, 1), far = sphere({0.1, 0, 2.5}, 0.5, 2);
  for (const Solids& solids : {Solids{near, far}, Solids{far, near}}) {
    const RenderedFrame f = Renderer::create()->render(solids, centred_camera(), kCameraAtOrigin);
    EXPECT_NEAR(f.depth_m.at<float>(240, 320), 1.7, 1e-6);
    EXPECT_EQ(f.owner.at<std::uint16_t>(240, 320), 1);
    // Beside the near sphere (76 px radius) only the far one (102 px around u = 340) is seen.
    EXPECT_EQ(f.owner.at<std::uint16_t>(240, 320 + 100), 2);
  }
}

TEST(RenderBuffers, ZBufferIsThePerPixelMinimumOfTheSolids) {
  // Interpenetrating solids whose depth ranges overlap: each pixel must show the nearest one.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Solids solids;
  for (int i = 0; i < 12; ++i) {
    const Vector3d c(0.3 * u(rng), 0.3 * u(rng), 2.0 + 0.3 * u(rng));
    const Matrix3d r = rotation(180 * u(rng), Vector3d(u(rng), u(rng), u(rng)));
    const Vector3d half(0.15 + 0.1 * u(rng), 0.15 + 0.1 * u(rng), 0.15 + 0.1 * u(rng));
    Primitive p = i % 3 == 0   ? ellipsoid(c, r, half)
                  : i % 3 == 1 ? box(c, r, half)
                               : capsule(c, c + r * Vector3d(0.3, 0, 0), 0.12, 0.06);
    p.owner = i + 1;
    solids.push_back(p);
  }
  const auto r = Renderer::create();
  const PinholeCamera cam = centred_camera();
  const RenderedFrame all = r->render(solids, cam, kCameraAtOrigin);
  cv::Mat nearest(cam.height, cam.width, CV_32FC1, cv::Scalar(0));
  cv::Mat owner(cam.height, cam.width, CV_16UC1, cv::Scalar(0));
  for (const Primitive& p : solids) {
    const cv::Mat d = r->render({p}, cam, kCameraAtOrigin).depth_m;
    for (int v = 0; v < cam.height; ++v)
      for (int x = 0; x < cam.width; ++x) {
        const float z = d.at<float>(v, x);
        float& best = nearest.at<float>(v, x);
        if (z > 0 && (best == 0 || z < best)) {
          best = z;
          owner.at<std::uint16_t>(v, x) = static_cast<std::uint16_t>(p.owner);
        }
      }
  }
  EXPECT_EQ(cv::norm(all.depth_m, nearest, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(all.owner, owner, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(all.depth_m), 20000);
}

TEST(RenderBuffers, OwnerAlbedoAndIncidence) {
  Primitive wall = plane({0, 0, 4.0}, -Vector3d::UnitZ());
  wall.material.ir_albedo = 0.3f;
  Primitive person = sphere({0, 0, 2.0}, 0.2, 7);
  person.material.ir_albedo = 0.8f;
  const PinholeCamera cam = centred_camera();
  const RenderedFrame f = Renderer::create()->render({wall, person}, cam, kCameraAtOrigin);
  EXPECT_EQ(f.owner.at<std::uint16_t>(240, 320), 7);
  EXPECT_EQ(f.owner.at<std::uint16_t>(0, 0), 0);
  EXPECT_FLOAT_EQ(f.ir_albedo.at<float>(240, 320), 0.8f);
  EXPECT_FLOAT_EQ(f.ir_albedo.at<float>(0, 0), 0.3f);
  // The sphere faces the central ray; a plane facing the camera has cos = 1 / |(a, b, 1)|.
  EXPECT_NEAR(f.cos_incidence.at<float>(240, 320), 1.0, 1e-6);
  const double a = -320 / 500.0, b = -240 / 500.0;
  EXPECT_NEAR(f.cos_incidence.at<float>(0, 0), 1.0 / std::sqrt(a * a + b * b + 1.0), 1e-6);
  // Near the sphere's rim the incidence is grazing.
  EXPECT_LT(f.cos_incidence.at<float>(240, 320 + 49), 0.3f);
  EXPECT_TRUE(f.colour.empty());
}

TEST(RenderBuffers, SolidsBehindTheCameraAreNotDrawn) {
  const RenderedFrame f = Renderer::create()->render(
      {sphere({0, 0, -2.0}, 0.5), box({0, 0, -3}, Matrix3d::Identity(), Vector3d::Constant(1)),
       plane({0, 0, -1.0}, Vector3d::UnitZ())},
      centred_camera(), kCameraAtOrigin);
  EXPECT_EQ(cv::countNonZero(f.depth_m), 0);
  EXPECT_EQ(cv::countNonZero(f.cos_incidence), 0);
}

TEST(RenderBuffers, StraddlingSolidsAreDrawnWhereInFront) {
  const PinholeCamera cam = centred_camera();
  // A wall-like box beside the camera from 1 m behind it to 3 m ahead; its inner face x = 0.5.
  const Primitive side = box({0.55, 0, 1.0}, Matrix3d::Identity(), {0.05, 1.0, 2.0});
  // A pole passing beside the camera from behind to ahead, on the left.
  const Primitive pole = capsule({-0.4, 0.0, -1.0}, {-0.4, 0.0, 2.0}, 0.05, 0.05);
  const RenderedFrame f = Renderer::create()->render({side, pole}, cam, kCameraAtOrigin);
  for (const int u : {500, 560, 639}) {
    const double a = (u - cam.cx) / cam.fx;
    const double z = 0.5 / a;  // where the pixel's ray meets x = 0.5
    ASSERT_LT(z, 3.0);
    EXPECT_NEAR(f.depth_m.at<float>(240, u), z, 1e-6) << "u " << u;
  }
  // Rays too central to reach x = 0.5 before z = 3 pass in front of the box's far end.
  EXPECT_EQ(f.depth_m.at<float>(240, 320 + 40), 0.0f);
  // The pole is seen nearest at the image's left edge (its front line x = -0.35).
  const double a = (0 - cam.cx) / cam.fx;
  EXPECT_NEAR(f.depth_m.at<float>(240, 0), -0.35 / a, 2e-3);
}

TEST(RenderBuffers, SolidAroundTheCameraIsNotDrawn) {
  const RenderedFrame f = Renderer::create()->render(
      {sphere({0, 0, 0.2}, 1.0), box({0, 0, 0}, Matrix3d::Identity(), Vector3d::Constant(0.5)),
       capsule({0, 0, -1}, {0, 0, 1}, 0.3, 0.3), sphere({0, 0, 5}, 1.0)},
      centred_camera(), kCameraAtOrigin);
  EXPECT_NEAR(f.depth_m.at<float>(240, 320), 4.0, 1e-6);
}

TEST(RenderBuffers, MaxDepthLimitsWhatIsDrawn) {
  RenderParams params;
  params.max_depth_m = 5.0;
  const RenderedFrame f =
      Renderer::create(params)->render({plane({0, 0, 6.0}, -Vector3d::UnitZ()),
                                        sphere({0.3, 0, 4.0}, 0.2), sphere({-0.3, 0, 7.0}, 0.5)},
                                       centred_camera(), kCameraAtOrigin);
  EXPECT_EQ(f.depth_m.at<float>(0, 0), 0.0f);
  EXPECT_NEAR(f.depth_m.at<float>(240, 320 + 38), 3.8, 1e-3);
  EXPECT_EQ(f.depth_m.at<float>(240, 320 - 21), 0.0f);
}

// A small room with a person-like stack of solids in front of it.
Solids room() {
  Solids s = {plane({0, 1.2, 0}, -Vector3d::UnitY()), plane({0, 0, 6}, -Vector3d::UnitZ()),
              plane({-2.5, 0, 0}, Vector3d::UnitX()), plane({2.5, 0, 0}, -Vector3d::UnitX()),
              box({1.2, 0.8, 4.0}, rotation(20, Vector3d::UnitY()), {0.5, 0.4, 0.3})};
  s[0].material.texture = Texture::wood;
  s[1].material.texture = Texture::fabric;
  s[4].material.texture = Texture::wood;
  return s;
}
Solids figure() {
  Solids s = {sphere({0, -0.5, 3.0}, 0.12, 1), capsule({0, -0.3, 3.0}, {0, 0.4, 3.0}, 0.18, 0.14),
              capsule({0.1, 0.4, 3.0}, {0.12, 1.2, 3.05}, 0.07, 0.05),
              box({1.2, 0.2, 3.9}, Matrix3d::Identity(), {0.2, 0.2, 0.2})};
  for (Primitive& p : s) p.owner = 1;
  s[1].material.texture = Texture::fabric;
  return s;
}

TEST(RenderOver, EqualsTheFullRender) {
  RenderParams params;
  params.colour = true;
  const auto r = Renderer::create(params);
  const PinholeCamera cam = centred_camera();
  Solids all = room();
  const Solids person = figure();
  all.insert(all.end(), person.begin(), person.end());
  const RenderedFrame full = r->render(all, cam, kCameraAtOrigin);
  const RenderedFrame background = r->render(room(), cam, kCameraAtOrigin);
  RenderedFrame over = r->render_over(background, person, cam, kCameraAtOrigin);
  auto expect_same = [](const RenderedFrame& a, const RenderedFrame& b) {
    EXPECT_EQ(cv::norm(a.depth_m, b.depth_m, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.ir_albedo, b.ir_albedo, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.cos_incidence, b.cos_incidence, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.owner, b.owner, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.colour, b.colour, cv::NORM_INF), 0.0);
  };
  expect_same(full, over);
  EXPECT_GT(cv::countNonZero(over.owner), 1000);
  // In place, over (a copy of) the background itself.
  RenderedFrame in_place{background.depth_m.clone(), background.ir_albedo.clone(),
                         background.cos_incidence.clone(), background.owner.clone(),
                         background.colour.clone()};
  r->render_over_into(in_place, person, cam, kCameraAtOrigin, in_place);
  expect_same(full, in_place);
}

TEST(RenderOver, PlanesAmongTheSolidsRespectTheBackground) {
  const auto r = Renderer::create();
  const PinholeCamera cam = centred_camera();
  const Solids background = {sphere({0, 0, 2.0}, 0.3), plane({0, 0, 6.0}, -Vector3d::UnitZ())};
  const Solids more = {plane({0, 0, 4.0}, Vector3d(0.2, 0.1, -1.0)), sphere({0.5, 0, 3.0}, 0.2)};
  Solids all = background;
  all.insert(all.end(), more.begin(), more.end());
  const RenderedFrame over =
      r->render_over(r->render(background, cam, kCameraAtOrigin), more, cam, kCameraAtOrigin);
  const RenderedFrame full = r->render(all, cam, kCameraAtOrigin);
  EXPECT_EQ(cv::norm(over.depth_m, full.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(over.cos_incidence, full.cos_incidence, cv::NORM_INF), 0.0);
  EXPECT_NEAR(over.depth_m.at<float>(240, 320), 1.7, 1e-6);  // the sphere before the plane
  EXPECT_NEAR(over.depth_m.at<float>(10, 10), full.depth_m.at<float>(10, 10), 0.0);
  EXPECT_LT(over.depth_m.at<float>(10, 10), 5.0);  // the new plane before the old one
}

TEST(RenderOver, RejectsABackgroundThatDoesNotFit) {
  const PinholeCamera cam = centred_camera();
  const RenderedFrame depth_only = Renderer::create()->render(room(), cam, kCameraAtOrigin);
  PinholeCamera small = cam;
  small.width = 320;
  EXPECT_THROW(Renderer::create()->render_over(depth_only, figure(), small, kCameraAtOrigin),
               BadInput);
  RenderParams colour;
  colour.colour = true;
  EXPECT_THROW(Renderer::create(colour)->render_over(depth_only, figure(), cam, kCameraAtOrigin),
               BadInput);
}

TEST(RenderBuffers, RenderingIsDeterministicAndReusesBuffers) {
  RenderParams params;
  params.colour = true;
  const auto r = Renderer::create(params);
  Solids all = room();
  const Solids person = figure();
  all.insert(all.end(), person.begin(), person.end());
  RenderedFrame a = r->render(all, centred_camera(), kCameraAtOrigin);
  const RenderedFrame b = r->render(all, centred_camera(), kCameraAtOrigin);
  EXPECT_EQ(cv::norm(a.depth_m, b.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.colour, b.colour, cv::NORM_INF), 0.0);
  const uchar* depth_memory = a.depth_m.data;
  const uchar* colour_memory = a.colour.data;
  r->render_into(room(), centred_camera(), kCameraAtOrigin, a);
  EXPECT_EQ(a.depth_m.data, depth_memory);
  EXPECT_EQ(a.colour.data, colour_memory);
  EXPECT_EQ(cv::countNonZero(a.owner), 0);  // every pixel rewritten
}

TEST(RenderParamsTest, ValidateNamesTheField) {
  RenderParams p;
  p.ambient = -0.1;
  try {
    Renderer::create(p);
    FAIL() << "no throw";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("ambient"), std::string::npos);
  }
  p = {};
  p.light_dir_w = Vector3d::Zero();
  EXPECT_THROW(Renderer::create(p), InvalidParams);
  p = {};
  p.max_depth_m = 0.0;
  EXPECT_THROW(Renderer::create(p), InvalidParams);
  PinholeCamera cam = centred_camera();
  cam.fx = 0.0;
  EXPECT_THROW(Renderer::create()->render({}, cam, kCameraAtOrigin), InvalidParams);
}

TEST(RenderParamsTest, DegenerateSolidsAreRejected) {
  const auto r = Renderer::create();
  const PinholeCamera cam = centred_camera();
  Primitive flat = sphere({0, 0, 2}, 0.2);
  flat.axes.col(1).setZero();
  EXPECT_THROW(r->render({flat}, cam, kCameraAtOrigin), std::invalid_argument);
  EXPECT_THROW(r->render({capsule({0, 0, 2}, {0, 0, 3}, 0.0, 0.0)}, cam, kCameraAtOrigin),
               std::invalid_argument);
  Primitive no_normal = plane({0, 0, 2}, Vector3d::UnitZ());
  no_normal.axes.col(2).setZero();
  EXPECT_THROW(r->render({no_normal}, cam, kCameraAtOrigin), std::invalid_argument);
  EXPECT_THROW(intersect(sphere({0, 0, 2}, 0.1), Vector3d::Zero(), Vector3d::Zero()),
               std::invalid_argument);
}

TEST(RenderGeometry, BoundsAreTight) {
  const Eigen::AlignedBox3d s = bounds(sphere({1, 2, 3}, 0.5));
  EXPECT_TRUE(s.min().isApprox(Vector3d(0.5, 1.5, 2.5)));
  EXPECT_TRUE(s.max().isApprox(Vector3d(1.5, 2.5, 3.5)));
  const Eigen::AlignedBox3d c = bounds(capsule({0, 0, 0}, {1, 0, 0}, 0.2, 0.1));
  EXPECT_TRUE(c.min().isApprox(Vector3d(-0.2, -0.2, -0.2)));
  EXPECT_TRUE(c.max().isApprox(Vector3d(1.1, 0.2, 0.2)));
  const Eigen::AlignedBox3d b = bounds(box({0, 0, 0}, rotation(45, Vector3d::UnitZ()), {1, 1, 1}));
  EXPECT_NEAR(b.max().x(), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(b.max().z(), 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(bounds(plane({0, 0, 0}, Vector3d::UnitZ())).max().x()));
}

TEST(RenderGeometry, IntersectGivesEntryAndOutwardNormal) {
  const auto hit =
      intersect(capsule({0, 0, 3}, {0, 0, 4}, 0.5, 0.2), Vector3d::Zero(), Vector3d(0, 0, 2));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 1.25, 1e-12);  // in units of |dir| = 2
  EXPECT_TRUE(hit->normal_w.isApprox(Vector3d(0, 0, -1)));
  EXPECT_FALSE(intersect(sphere({0, 0, 3}, 0.5), Vector3d::Zero(), Vector3d(0, 0, -1)));
  EXPECT_FALSE(intersect(sphere({0, 0, 0}, 0.5), Vector3d::Zero(), Vector3d(0, 0, 1)));
  const auto wall =
      intersect(plane({0, 0, 2}, Vector3d::UnitZ()), Vector3d::Zero(), Vector3d(0, 1, 1));
  ASSERT_TRUE(wall.has_value());
  EXPECT_NEAR(wall->t, 2.0, 1e-12);
}

// --- Colour and textures -----------------------------------------------------------------------

RenderedFrame colour_render(const Solids& solids, const PinholeCamera& cam,
                            const Eigen::Isometry3d& pose) {
  RenderParams params;
  params.colour = true;
  return Renderer::create(params)->render(solids, cam, pose);
}

TEST(RenderColour, LambertShadingFollowsTheLight) {
  // Lit from +x (in W = C: image right): the sphere's right side is brighter than its left.
  RenderParams params;
  params.colour = true;
  params.light_dir_w = Vector3d::UnitX();
  Primitive s = sphere({0, 0, 2}, 0.4);
  s.material.colour_bgr = {200, 200, 200};
  const RenderedFrame f = Renderer::create(params)->render({s}, centred_camera(), kCameraAtOrigin);
  const cv::Vec3b right = f.colour.at<cv::Vec3b>(240, 320 + 80);
  const cv::Vec3b left = f.colour.at<cv::Vec3b>(240, 320 - 80);
  EXPECT_GT(right[1], left[1] + 40);
  EXPECT_EQ(f.colour.at<cv::Vec3b>(0, 0), params.background_bgr);
}

TEST(RenderColour, FabricStripesFadeWithDistance) {
  // The same striped cloth near and far: its stripes show up close and average out far away.
  auto stripe_contrast = [](double z) {
    Primitive wall = plane({0, 0, z}, -Vector3d::UnitZ());
    wall.axes.col(0) = Vector3d::UnitX();
    wall.axes.col(1) = Vector3d::UnitY();
    wall.material.texture = Texture::fabric;
    wall.material.colour_bgr = {200, 200, 200};
    wall.material.colour2_bgr = {20, 20, 20};
    RenderParams params;
    params.colour = true;
    params.camera_light = 0.0;  // uniform light: only the texture varies
    params.light_dir_w = -Vector3d::UnitZ();
    const RenderedFrame f =
        Renderer::create(params)->render({wall}, centred_camera(), kCameraAtOrigin);
    cv::Mat grey;
    cv::cvtColor(f.colour(cv::Rect(300, 220, 40, 40)), grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    return stddev[0];
  };
  EXPECT_GT(stripe_contrast(1.0), 5.0);
  EXPECT_LT(stripe_contrast(30.0), 1.0);
}

// A bust: a head of 0.15 m x 0.22 m with a face on its forward side, a neck, shoulders and a
// torso, standing `distance_m` ahead of a level camera 1.6 m up, at the camera's height.
Solids bust(double distance_m, double yaw_deg) {
  const double a = yaw_deg * M_PI / 180.0;
  const Vector3d forward(-std::sin(a), -std::cos(a), 0), up = Vector3d::UnitZ();
  const Vector3d right = forward.cross(up), c(0, distance_m, 1.6);
  Primitive head;
  head.shape = Shape::ellipsoid;
  head.p0 = c;
  head.axes.col(0) = right * 0.075;
  head.axes.col(1) = forward * 0.095;
  head.axes.col(2) = up * 0.11;
  head.material = {{140, 170, 215}, {30, 40, 60}, 0.6f, Texture::face};
  Primitive neck = capsule(c - up * 0.2, c - up * 0.06, 0.05, 0.05);
  neck.material.colour_bgr = {130, 160, 205};
  const Material shirt{{120, 60, 40}, {90, 40, 30}, 0.6f, Texture::fabric};
  Primitive shoulders =
      capsule(c - up * 0.22 - right * 0.17, c - up * 0.22 + right * 0.17, 0.065, 0.065);
  shoulders.material = shirt;
  Primitive torso =
      ellipsoid(c - up * 0.42 - forward * 0.02, Matrix3d::Identity(), {0.2, 0.12, 0.22});
  torso.axes.col(0) = right * 0.2;
  torso.axes.col(1) = forward * 0.12;
  torso.axes.col(2) = up * 0.22;
  torso.material = shirt;
  Primitive wall = plane({0, distance_m + 1.5, 0}, -Vector3d::UnitY());
  wall.material.colour_bgr = {200, 205, 210};
  Primitive floor = plane(Vector3d::Zero(), Vector3d::UnitZ());
  floor.material = {{90, 110, 130}, {50, 70, 90}, 0.5f, Texture::wood};
  Solids s = {head, neck, shoulders, torso, wall, floor};
  for (std::size_t i = 0; i < 4; ++i) s[i].owner = 1;
  return s;
}

class HaarFace : public ::testing::TestWithParam<double> {
 protected:
  void SetUp() override {
    const std::string path = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
    if (!std::ifstream(path).good()) GTEST_SKIP() << path << " is missing (package opencv-data)";
    ASSERT_TRUE(cascade_.load(path));
  }
  std::vector<cv::Rect> faces(double distance_m, double yaw_deg) {
    GroundFrame ground;
    ground.height_m = 1.6;
    const RenderedFrame f =
        colour_render(bust(distance_m, yaw_deg), cam_, ground.ground_from_camera());
    cv::Mat grey;
    cv::cvtColor(f.colour, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Rect> found;
    cascade_.detectMultiScale(grey, found, 1.1, 3, 0, cv::Size(24, 24));
    return found;
  }
  cv::CascadeClassifier cascade_;
  PinholeCamera cam_;
};

TEST_P(HaarFace, FoundWhenFacingTheCamera) {
  const double d = GetParam();
  const std::vector<cv::Rect> found = faces(d, 0.0);
  ASSERT_EQ(found.size(), 1u);
  // Near the projected head: it holds the head's centre and is about the head's width.
  const cv::Point2d head(cam_.cx, cam_.cy);
  const double head_px = cam_.fx * 0.15 / (d - 0.095);
  EXPECT_TRUE(found[0].contains(head)) << found[0];
  EXPECT_GT(found[0].width, 0.6 * head_px);
  EXPECT_LT(found[0].width, 1.8 * head_px);
}

TEST_P(HaarFace, NotFoundFromBehind) { EXPECT_TRUE(faces(GetParam(), 180.0).empty()); }

INSTANTIATE_TEST_SUITE_P(Distances, HaarFace, ::testing::Values(1.0, 1.5, 2.0, 2.5));

TEST(RenderColour, HairCoversTopAndBackSkinTheFace) {
  GroundFrame ground;
  ground.height_m = 1.6;
  Solids s = bust(1.2, 0.0);
  s[0].material.texture = Texture::hair;
  const PinholeCamera cam;
  const RenderedFrame front = colour_render(s, cam, ground.ground_from_camera());
  s = bust(1.2, 180.0);
  s[0].material.texture = Texture::hair;
  const RenderedFrame back = colour_render(s, cam, ground.ground_from_camera());
  auto grey = [](const RenderedFrame& f, int v, int u) {
    const cv::Vec3b c = f.colour.at<cv::Vec3b>(v, u);
    return (c[0] + c[1] + c[2]) / 3.0;
  };
  // The face's centre is skin, much brighter than the hair seen there from behind.
  EXPECT_GT(grey(front, 240, 320), grey(back, 240, 320) + 60);
  // The crown is hair from both sides.
  const int crown = 240 - static_cast<int>(525 * 0.1 / 1.1);
  EXPECT_LT(std::abs(grey(front, crown, 320) - grey(back, crown, 320)), 20);
}

}  // namespace
}  // namespace orient::sim
