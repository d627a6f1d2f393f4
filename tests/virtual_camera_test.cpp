#include "orient/virtual_camera.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "support/synthetic_depth.hpp"

namespace orient {
namespace {

// A VGA Kinect (f = 525 px) and analytic depth renders through it: depth along C's z, 0 = hole.
const PinholeCamera kVga{};

using DepthOfRay = std::function<double(const Eigen::Vector3d& ray)>;  // ray (x, y, 1) in C

DepthFrame render(const PinholeCamera& k, const DepthOfRay& depth_of) {
  DepthFrame f;
  f.depth.create(k.height, k.width, CV_32FC1);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      f.depth.at<float>(v, u) =
          static_cast<float>(depth_of({(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0}));
  return f;
}

// The plane n . p = offset (in C), 0 where the ray misses it.
DepthOfRay plane(const Eigen::Vector3d& n, double offset) {
  return [=](const Eigen::Vector3d& r) {
    const double t = offset / n.dot(r);
    return t > 0.0 ? t : 0.0;
  };
}

// Near intersection of the ray t r with the sphere |p - c| = radius, or -1 (miss).
double sphere_hit(const Eigen::Vector3d& r, const Eigen::Vector3d& c, double radius) {
  const double a = r.squaredNorm(), b = r.dot(c),
               disc = b * b - a * (c.squaredNorm() - radius * radius);
  return disc < 0.0 ? -1.0 : (b - std::sqrt(disc)) / a;
}

// The square box whose centre is the projection of c, as wide as the sphere's projection.
Box sphere_box(const PinholeCamera& k, const Eigen::Vector3d& c, double radius) {
  const Eigen::Vector2d centre = k.project(c);
  const double side = 2.0 * k.fx * radius / std::sqrt(c.squaredNorm() - radius * radius);
  return Box::from_center(centre.x(), centre.y(), side, side);
}

Eigen::Vector2d centre(const VirtualCamera& vc) {
  return Eigen::Vector2d::Constant(0.5 * (vc.size_px() - 1));
}

// Boxes spread over the VGA image, including its corners and a wide and a tall box.
std::vector<Box> test_boxes() {
  return {Box::from_center(319.5, 239.5, 80, 120), Box::from_center(600, 240, 60, 110),
          Box::from_center(20, 30, 40, 60),        Box::from_center(610, 460, 70, 50),
          Box::from_center(150, 400, 200, 60),     Box::from_center(500, 100, 30, 200)};
}

TEST(VirtualCameraParams, DefaultsValidAndBadFieldsNamed) {
  EXPECT_NO_THROW(VirtualCameraParams{}.validate());
  const auto expect_named = [](VirtualCameraParams p, const std::string& field) {
    try {
      p.validate();
      FAIL() << field << " accepted";
    } catch (const InvalidParams& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  VirtualCameraParams p;
  p.crop_px = 4;
  expect_named(p, "crop_px");
  p = {};
  p.margin = 0.9;
  expect_named(p, "margin");
  p = {};
  p.margin = std::nan("");
  expect_named(p, "margin");
  p = {};
  p.depth_blend_step_m = -0.01;
  expect_named(p, "depth_blend_step_m");
  p = {};
  p.rotation = static_cast<VirtualRotation>(7);
  expect_named(p, "rotation");
  p = {};
  p.crop_px = 0;
  EXPECT_THROW(make_virtual_camera(kVga, test_boxes()[0], p), InvalidParams);
  EXPECT_THROW(make_virtual_camera(kVga, test_boxes()[0], {}, Eigen::Vector3d::Zero()),
               InvalidParams);
}

TEST(VirtualCamera, BadBoxesAndFramesAreBadInput) {
  EXPECT_THROW(make_virtual_camera(kVga, Box{10, 10, 0, 20}), BadInput);
  EXPECT_THROW(make_virtual_camera(kVga, Box{std::nan(""), 10, 10, 20}), BadInput);
  // A box whose corners span more than the half space in front of the virtual camera.
  EXPECT_THROW(make_virtual_camera(kVga, Box{-1e6, 200, 2e6 + 100, 50}), BadInput);
  const VirtualCamera vc = make_virtual_camera(kVga, test_boxes()[1]);
  PinholeCamera small = kVga;
  small.width = 320;
  small.height = 240;
  EXPECT_THROW(virtual_crop_depth(render(small, plane({0, 0, 1}, 2.0)), vc), BadInput);
  EXPECT_THROW(virtual_crop_image(cv::Mat(240, 320, CV_8UC3), vc), BadInput);
  EXPECT_THROW(virtual_crop_image(cv::Mat(), vc), BadInput);
}

TEST(VirtualCamera, IdentityRotationForABoxOnThePrincipalPoint) {
  for (const VirtualRotation rot : {VirtualRotation::zero_roll, VirtualRotation::minimal}) {
    VirtualCameraParams p;
    p.rotation = rot;
    const VirtualCamera vc =
        make_virtual_camera(kVga, Box::from_center(kVga.cx, kVga.cy, 60, 90), p);
    EXPECT_TRUE(vc.camera_from_virtual.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    // f' fits the box's height (90 px) into the crop: 96 / 90 x 525.
    EXPECT_NEAR(vc.focal_px(), 525.0 * 96 / 90, 1e-9);
  }
  // A pitched camera has no roll either: its x axis is already level.
  Camera cam;
  cam.ground.pitch_deg = 25.0;
  const VirtualCamera vc = make_virtual_camera(cam, Box::from_center(kVga.cx, kVga.cy, 60, 90));
  EXPECT_TRUE(vc.camera_from_virtual.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(VirtualCamera, BoxCentreMapsToCropCentre) {
  for (const VirtualRotation rot : {VirtualRotation::zero_roll, VirtualRotation::minimal})
    for (const Box& box : test_boxes()) {
      VirtualCameraParams p;
      p.rotation = rot;
      const VirtualCamera vc = make_virtual_camera(kVga, box, p);
      const Eigen::Vector2d c = vc.to_crop({box.cx(), box.cy()});
      EXPECT_NEAR(c.x(), 47.5, 1e-9);
      EXPECT_NEAR(c.y(), 47.5, 1e-9);
      const Eigen::Vector2d back = vc.to_source(centre(vc));
      EXPECT_NEAR(back.x(), box.cx(), 1e-9);
      EXPECT_NEAR(back.y(), box.cy(), 1e-9);
      // The rotation is proper and its z axis is the centre's ray.
      const Eigen::Matrix3d& r = vc.camera_from_virtual;
      EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
      EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
      // Eq. 12: the homography agrees with to_source.
      const Eigen::Vector3d q = vc.homography() * Eigen::Vector3d(10, 80, 1);
      const Eigen::Vector2d s = vc.to_source({10, 80});
      EXPECT_NEAR(q.x() / q.z(), s.x(), 1e-9);
      EXPECT_NEAR(q.y() / q.z(), s.y(), 1e-9);
    }
}

TEST(VirtualCamera, WholeBoxFitsAndTouchesTheCropEdge) {
  for (const VirtualFit fit : {VirtualFit::corners, VirtualFit::edge_midpoints})
    for (const double margin : {1.0, 1.25})
      for (const Box& box : test_boxes()) {
        VirtualCameraParams p;
        p.fit = fit;
        p.margin = margin;
        p.crop_px = 64;
        const VirtualCamera vc = make_virtual_camera(kVga, box, p);
        const double limit = 32.0 / margin;
        double max_corner = 0.0, max_midpoint = 0.0;
        // The box's image in C' is a convex quadrilateral: its corners within the crop put the
        // whole box in it.
        for (const double fu : {0.0, 0.5, 1.0})
          for (const double fv : {0.0, 0.5, 1.0}) {
            const Eigen::Vector2d q = vc.to_crop({box.x + fu * box.w, box.y + fv * box.h});
            const double off = (q - centre(vc)).cwiseAbs().maxCoeff();
            double& max = fu != 0.5 && fv != 0.5 ? max_corner : max_midpoint;
            max = std::max(max, off);
          }
        if (fit == VirtualFit::corners) {
          EXPECT_NEAR(max_corner, limit, 1e-9) << "the box does not touch the crop's edge";
          EXPECT_LE(max_midpoint, limit + 1e-9);
        } else {
          EXPECT_NEAR(max_midpoint, limit, 1e-9);
          EXPECT_GE(max_corner, limit - 1e-9);
        }
      }
}

TEST(VirtualCamera, ZeroRollKeepsTheVirtualXAxisLevelMinimalRotationRolls) {
  const Box corner = Box::from_center(40, 30, 60, 80);  // top-left of the image
  VirtualCameraParams p;
  const Eigen::Vector3d x_zero_roll =
      make_virtual_camera(kVga, corner, p).camera_from_virtual.col(0);
  EXPECT_NEAR(x_zero_roll.y(), 0.0, 1e-12);
  p.rotation = VirtualRotation::minimal;
  const Eigen::Matrix3d r = make_virtual_camera(kVga, corner, p).camera_from_virtual;
  // 002's Rodrigues rotation (Eqs. 3-4) rolls this diagonal box's crop by 4.9 degrees.
  EXPECT_GT(std::abs(r.col(0).y()), std::sin(deg2rad(1.0)));
  // Its axis is perpendicular to the optical axis: the rotation has no component about z.
  const Eigen::AngleAxisd aa(r);
  EXPECT_NEAR(aa.axis().z(), 0.0, 1e-12);
  EXPECT_NEAR(std::cos(aa.angle()), Eigen::Vector3d(r.col(2)).z(), 1e-12);  // Eq. 4

  // With a pitched camera, the level x axis is the floor's, not the camera's.
  Camera cam;
  cam.ground.pitch_deg = 20.0;
  const Eigen::Matrix3d rp = make_virtual_camera(cam, corner).camera_from_virtual;
  const Eigen::Vector3d x_g = cam.ground.ground_from_camera().linear() * rp.col(0);
  EXPECT_NEAR(x_g.z(), 0.0, 1e-12);
  EXPECT_GT(std::abs(rp.col(0).y()), 1e-3);
}

TEST(VirtualCamera, PointDepthSurvivesTheDepthRemap) {
  // A plane tilted in both directions, 2.5 m ahead, and a box at the image's right edge.
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const double offset = 2.5;
  DepthFrame f = render(kVga, plane(n, offset));
  // The same frame as 16-bit millimetres.
  DepthFrame f16;
  f.depth.convertTo(f16.depth, CV_16UC1, 1000.0);
  f16.depth_scale = 0.001;
  const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(560, 120, 90, 130));
  const cv::Mat z = virtual_crop_depth(f, vc), z16 = virtual_crop_depth(f16, vc);
  ASSERT_EQ(z.type(), CV_32FC1);
  ASSERT_EQ(z.rows, 96);
  double largest_plain_error = 0.0;
  for (const int i : {5, 30, 47, 70, 90})
    for (const int j : {3, 47, 92}) {
      // The 3D point the crop pixel (i, j) shows: its ray in C' meets the plane.
      const Eigen::Vector3d ray_c = vc.to_camera(vc.intrinsics.back_project(i, j, 1.0));
      const Eigen::Vector3d p = ray_c * offset / n.dot(ray_c);
      const double z_virtual = vc.to_virtual(p).z();
      EXPECT_NEAR(z.at<float>(j, i), z_virtual, 1e-3) << i << "," << j;
      EXPECT_NEAR(z16.at<float>(j, i), z_virtual, 1.5e-3) << i << "," << j;
      largest_plain_error = std::max(largest_plain_error, std::abs(p.z() - z_virtual));
    }
  // A plain pixel remap (z in C) would be off by far more than the tolerance.
  EXPECT_GT(largest_plain_error, 0.3);
}

TEST(VirtualCamera, OffAxisSphereLooksLikeAnOnAxisOne) {
  constexpr double kRadius = 0.15;
  // At the edge of a VGA Kinect's 63-degree field of view: x / z = +-0.5.
  for (const double depth : {2.0, 3.0})
    for (const double x : {-0.5 * depth, 0.5 * depth})
      for (const double y : {0.0, 0.6}) {
        const Eigen::Vector3d c(x, y, depth);
        const DepthFrame f = render(kVga, [&](const Eigen::Vector3d& r) {
          return std::max(0.0, sphere_hit(r, c, kRadius));
        });
        VirtualCameraParams p;
        p.margin = 1.2;
        const VirtualCamera vc = make_virtual_camera(kVga, sphere_box(kVga, c, kRadius), p);
        const cv::Mat z = virtual_crop_depth(f, vc);
        // In C' the sphere is on the axis at the same range: render that directly through K_C'.
        const Eigen::Vector3d on_axis(0, 0, c.norm());
        const PinholeCamera& kv = vc.intrinsics;
        double max_error = 0.0;
        int compared = 0;
        for (int j = 0; j < kv.height; ++j)
          for (int i = 0; i < kv.width; ++i) {
            // Away from the silhouette, where the sample's neighbours are all on the sphere.
            const Eigen::Vector3d ray((i - kv.cx) / kv.fx, (j - kv.cy) / kv.fy, 1.0);
            if (sphere_hit(ray, on_axis, 0.9 * kRadius) < 0) continue;
            const double expected = sphere_hit(ray, on_axis, kRadius);
            max_error = std::max(max_error, std::abs(z.at<float>(j, i) - expected));
            ++compared;
          }
        EXPECT_GT(compared, 3000);
        EXPECT_LT(max_error, 1e-3) << x << " " << y << " " << depth;
        // The nearest point is straight ahead, at the crop's centre (96 px: between 47 and 48).
        EXPECT_NEAR(z.at<float>(47, 47), c.norm() - kRadius, 2e-3);
      }
}

TEST(VirtualCamera, OffAxisFrontoParallelPlaneTiltsByTheBearing) {
  // Up to +-1.5 m at 3 m, +-1 m at 2 m: the edge of a VGA Kinect's 63-degree field of view.
  for (const double depth : {2.0, 3.0})
    for (const double x : {-0.5 * depth, -0.5, 0.0, 0.5 * depth}) {
      const DepthFrame f = render(kVga, plane({0, 0, 1}, depth));
      const Eigen::Vector2d centre_px = kVga.project({x, 0.0, depth});
      const VirtualCamera vc =
          make_virtual_camera(kVga, Box::from_center(centre_px.x(), centre_px.y(), 60, 90));
      const cv::Mat z = virtual_crop_depth(f, vc);
      // Two points on the crop's centre row, in C' metres: the slope dz'/dx' is tan(bearing).
      const double f_v = vc.focal_px(), c_v = vc.intrinsics.cx;
      const auto x_v = [&](int i) { return (i - c_v) / f_v * z.at<float>(48, i); };
      const double slope = (z.at<float>(48, 80) - z.at<float>(48, 15)) / (x_v(80) - x_v(15));
      EXPECT_NEAR(slope, x / depth, 2e-3) << x << " " << depth;  // tan(atan2(x, depth))
      // At the centre, depth in C' is the range to the plane along the ray.
      const double range = std::hypot(x, depth);
      EXPECT_NEAR(0.5 * (z.at<float>(47, 47) + z.at<float>(48, 48)), range, 2e-3);
    }
}

// How unlike two crops' depth reliefs are, metres: over the pixels of the person in both (valid
// and within 0.5 m of the crop's central median), the mean |d - median(d)| of the differences
// d = a - b, so that neither a depth offset nor the choice of a reference point counts.
double relief_difference_m(const cv::Mat& a, const cv::Mat& b) {
  const auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v.at(v.size() / 2);
  };
  const auto centre_median = [&](const cv::Mat& c) {
    std::vector<float> v;
    for (int j = c.rows * 2 / 5; j < c.rows * 3 / 5; ++j)
      for (int i = c.cols * 2 / 5; i < c.cols * 3 / 5; ++i)
        if (c.at<float>(j, i) > 0.0f) v.push_back(c.at<float>(j, i));
    return median(v);
  };
  const float ra = centre_median(a), rb = centre_median(b);
  std::vector<float> d;
  for (int j = 0; j < a.rows; ++j)
    for (int i = 0; i < a.cols; ++i) {
      const float za = a.at<float>(j, i), zb = b.at<float>(j, i);
      if (za > 0.0f && zb > 0.0f && std::abs(za - ra) < 0.5f && std::abs(zb - rb) < 0.5f)
        d.push_back(za - zb);
    }
  EXPECT_GT(d.size(), 500u);
  const float m = median(d);
  double sum = 0.0;
  for (const float x : d) sum += std::abs(x - m);
  return sum / static_cast<double>(d.size());
}

TEST(VirtualCamera, OffAxisPersonCropResemblesTheOnAxisOne) {
  // A body at x = +-0.5 y, y = 2 and 3 m ahead (bearing 26.6 degrees, the edge of the view), and
  // the same body on the axis at the same range with the same yaw r relative to the ray through it
  // (alpha = r - bearing). Crops: plain (the box's bounding square scaled to 96 x 96, nearest
  // pixel, no rotation) in depth along C's axis and in range (what HogRegressor uses), and the
  // virtual camera with either fit. docs/virtual-camera.md quotes the printed means.
  const Camera cam = synth::camera(640, 480);
  const auto plain = [&](const DepthFrame& frame, const Box& b, bool range) {
    VirtualCamera vc;  // identity rotation: z' = z
    vc.source = cam.pinhole;
    const double side = std::max(b.w, b.h), f = cam.pinhole.fx * 96 / side;
    vc.intrinsics = {96,
                     96,
                     f,
                     f,
                     47.5 - (b.cx() - cam.pinhole.cx) * f / cam.pinhole.fx,
                     47.5 - (b.cy() - cam.pinhole.cy) * f / cam.pinhole.fy};
    VirtualCameraParams nearest;
    nearest.depth_blend_step_m = 0.0;
    cv::Mat z = virtual_crop_depth(frame, vc, nearest);
    for (int j = 0; j < 96 && range; ++j)
      for (int i = 0; i < 96; ++i) {
        const Eigen::Vector2d s = vc.to_source({i, j});
        z.at<float>(j, i) *= static_cast<float>(cam.pinhole.back_project(s.x(), s.y(), 1.0).norm());
      }
    return z;
  };
  VirtualCameraParams mid;
  mid.fit = VirtualFit::edge_midpoints;
  const auto virtual_z = [&](const DepthFrame& frame, const Box& b, const VirtualCameraParams& p) {
    return virtual_crop_depth(frame, make_virtual_camera(cam, b, p), p);
  };
  // Per crop: plain z, plain range, virtual corners, virtual edge midpoints.
  double sum[4] = {0.0, 0.0, 0.0, 0.0}, worst[4] = {0.0, 0.0, 0.0, 0.0},
         size_error[4] = {0.0, 0.0, 0.0, 0.0};
  int cases = 0;
  for (const double y : {2.0, 3.0})
    for (const double x : {-0.5 * y, 0.5 * y})
      for (const double r : {0.0, 45.0, 90.0, 135.0, 180.0, -90.0}) {
        const double bearing = rad2deg(std::atan2(x, y));
        synth::Scene on, off;
        synth::add_person(on, 0.0, std::hypot(x, y), r);
        synth::add_person(off, x, y, wrap_deg(r - bearing));
        const synth::Rendered ron = synth::render(on, cam), roff = synth::render(off, cam);
        const DepthFrame &fon = ron.frame, &foff = roff.frame;
        const Box &bon = ron.persons.at(0), &boff = roff.persons.at(0);
        const cv::Mat crops_on[4] = {plain(fon, bon, false), plain(fon, bon, true),
                                     virtual_z(fon, bon, {}), virtual_z(fon, bon, mid)};
        const cv::Mat crops_off[4] = {plain(foff, boff, false), plain(foff, boff, true),
                                      virtual_z(foff, boff, {}), virtual_z(foff, boff, mid)};
        double e[4];
        for (int k = 0; k < 4; ++k) {
          e[k] = relief_difference_m(crops_on[k], crops_off[k]);
          sum[k] += e[k];
          worst[k] = std::max(worst[k], e[k]);
          // The person's linear size in the crop, off-axis against on-axis.
          const double size = std::sqrt(static_cast<double>(cv::countNonZero(crops_off[k])) /
                                        cv::countNonZero(crops_on[k]));
          size_error[k] = std::max(size_error[k], std::abs(size - 1.0));
        }
        EXPECT_LT(e[3], 0.5 * e[0]) << x << " " << y << " " << r;
        EXPECT_LT(e[3], 0.015) << x << " " << y << " " << r;
        ++cases;
      }
  const char* names[4] = {"plain z", "plain range", "virtual corners", "virtual edge midpoints"};
  std::printf(
      "off-axis crop against the on-axis one over %d cases: relief difference mean "
      "(worst), mm; worst person size error, %%\n",
      cases);
  for (int k = 0; k < 4; ++k)
    std::printf("  %-22s %5.1f (%5.1f)  %4.1f %%\n", names[k], 1000 * sum[k] / cases,
                1000 * worst[k], 100 * size_error[k]);
  EXPECT_GT(sum[0] / cases, 0.02);
  EXPECT_LT(sum[2], 0.5 * sum[0]);
  EXPECT_LT(sum[3], sum[2]);
  EXPECT_LT(sum[3], sum[1]);
}

TEST(VirtualCamera, DepthIsNeverBlendedWithHolesOrAcrossEdges) {
  // On the axis (identity rotation: z' = z), a plane at 2 m with hole columns, a step to 3 m in
  // the lower half; the crop samples between source pixels (f' = 1.6 f).
  DepthFrame f = render(kVga, plane({0, 0, 1}, 2.0));
  for (int v = 0; v < kVga.height; ++v)
    for (int u = 0; u < kVga.width; ++u) {
      if (v >= 240) f.depth.at<float>(v, u) = 3.0f;
      if (u % 3 == 0 && u < 320) f.depth.at<float>(v, u) = 0.0f;
    }
  for (const double step : {0.05, 0.0}) {
    VirtualCameraParams p;
    p.depth_blend_step_m = step;
    const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(319.5, 239.5, 60, 60), p);
    ASSERT_GT(vc.focal_px(), 1.5 * kVga.fx);
    const cv::Mat z = virtual_crop_depth(f, vc, p);
    int holes = 0, valid = 0;
    for (int j = 0; j < z.rows; ++j)
      for (int i = 0; i < z.cols; ++i) {
        const float d = z.at<float>(j, i);
        const bool allowed = d == 0.0f || std::abs(d - 2.0f) < 1e-5f || std::abs(d - 3.0f) < 1e-5f;
        EXPECT_TRUE(allowed) << "blended value " << d << " at " << i << "," << j;
        (d == 0.0f ? holes : valid)++;
      }
    EXPECT_GT(holes, 100);
    EXPECT_GT(valid, 100);
  }
}

TEST(VirtualCamera, DepthIsBilinearOnSmoothSurfaces) {
  // Depth linear in the column (identity rotation): the crop must follow it between pixels, which
  // the nearest pixel (up to half a source pixel off, 2 mm here) would not.
  DepthFrame f;
  f.depth.create(kVga.height, kVga.width, CV_32FC1);
  for (int v = 0; v < kVga.height; ++v)
    for (int u = 0; u < kVga.width; ++u)
      f.depth.at<float>(v, u) = 2.0f + 0.004f * static_cast<float>(u - 320);
  const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(319.5, 239.5, 60, 60));
  const cv::Mat z = virtual_crop_depth(f, vc);
  for (const int i : {3, 20, 33, 50, 71, 94}) {
    const double u = vc.to_source({i, 40}).x();
    EXPECT_NEAR(z.at<float>(40, i), 2.0 + 0.004 * (u - 320), 1e-5) << i;
  }
}

TEST(VirtualCamera, ColourIsBilinearThroughTheHomography) {
  // Channels linear in the source pixel: bilinear interpolation reproduces them exactly.
  cv::Mat image(kVga.height, kVga.width, CV_8UC3);
  for (int v = 0; v < kVga.height; ++v)
    for (int u = 0; u < kVga.width; ++u)
      image.at<cv::Vec3b>(v, u) = {static_cast<std::uint8_t>(u / 3),
                                   static_cast<std::uint8_t>(v / 2), 77};
  cv::Mat linear(kVga.height, kVga.width, CV_32FC3);
  for (int v = 0; v < kVga.height; ++v)
    for (int u = 0; u < kVga.width; ++u) linear.at<cv::Vec3f>(v, u) = {u / 3.0f, v / 2.0f, 77.0f};
  const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(520, 340, 80, 110));
  const cv::Mat crop8 = virtual_crop_image(image, vc), crop = virtual_crop_image(linear, vc);
  ASSERT_EQ(crop.size(), cv::Size(96, 96));
  ASSERT_EQ(crop8.type(), CV_8UC3);
  for (const int i : {0, 31, 47, 66, 95})
    for (const int j : {0, 50, 95}) {
      const Eigen::Vector2d s = vc.to_source({i, j});
      const cv::Vec3f c = crop.at<cv::Vec3f>(j, i);
      EXPECT_NEAR(c[0], s.x() / 3.0, 0.01);
      EXPECT_NEAR(c[1], s.y() / 2.0, 0.01);
      EXPECT_NEAR(c[2], 77.0, 1e-4);
      EXPECT_NEAR(crop8.at<cv::Vec3b>(j, i)[0], s.x() / 3.0, 1.5);
    }
}

TEST(VirtualCamera, CropFrameCarriesColourPoseAndTime) {
  DepthFrame f16;
  render(kVga, plane({0, 0, 1}, 2.0)).depth.convertTo(f16.depth, CV_16UC1, 1000.0);
  f16.colour = cv::Mat(kVga.height, kVga.width, CV_8UC3, cv::Scalar(10, 20, 30));
  f16.number = 12;
  f16.timestamp_s = 0.4;
  Eigen::Isometry3d t_wc = Eigen::Isometry3d::Identity();
  t_wc.translation() = Eigen::Vector3d(1, 2, 1.2);
  t_wc.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  f16.world_from_camera = t_wc;
  const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(100, 300, 50, 80));
  const DepthFrame crop = virtual_crop(f16, vc);
  EXPECT_NO_THROW(crop.validate());
  EXPECT_EQ(crop.number, 12);
  EXPECT_EQ(crop.timestamp_s, 0.4);
  EXPECT_EQ(crop.depth.type(), CV_32FC1);
  EXPECT_EQ(crop.colour.at<cv::Vec3b>(47, 47), cv::Vec3b(10, 20, 30));
  ASSERT_TRUE(crop.world_from_camera.has_value());
  // A point in C' reaches the same world point through either pose.
  const Eigen::Vector3d p_v(0.1, -0.2, 2.0);
  EXPECT_TRUE((*crop.world_from_camera * p_v).isApprox(t_wc * vc.to_camera(p_v), 1e-12));
  f16.world_from_camera.reset();
  EXPECT_FALSE(virtual_crop(f16, vc).world_from_camera.has_value());
}

TEST(WeakPerspective, RootProjectsToScaledTranslationAtEq13Depth) {
  const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(580, 380, 70, 100));
  const WeakPerspective wp{0.8, {0.1, -0.05}};
  const double tz = weak_perspective_depth_m(vc, wp);
  EXPECT_NEAR(tz, 2.0 * vc.focal_px() / (0.8 * 96), 1e-12);  // Eq. 13
  const Eigen::Isometry3d t_cb = camera_from_body(vc, wp);
  // The root through the real camera and back into the crop lands at s t (normalised).
  const Eigen::Vector3d root_c = t_cb.translation();
  const Eigen::Vector2d q = (vc.to_crop(kVga.project(root_c)) - centre(vc)) / 48.0;
  EXPECT_NEAR(q.x(), 0.8 * 0.1, 1e-9);
  EXPECT_NEAR(q.y(), 0.8 * -0.05, 1e-9);
  EXPECT_NEAR(vc.to_virtual(root_c).z(), tz, 1e-9);
  // A body point in the root's plane (X_z = 0) projects exactly to s (X + t) as well.
  const Eigen::Vector3d x_b(0.3, -0.2, 0.0);
  const Eigen::Vector2d qx = (vc.to_crop(kVga.project(t_cb * x_b)) - centre(vc)) / 48.0;
  EXPECT_NEAR(qx.x(), 0.8 * (0.3 + 0.1), 1e-9);
  EXPECT_NEAR(qx.y(), 0.8 * (-0.2 - 0.05), 1e-9);
  // The body frame's axes: C_CB = C_CC' C_C'B.
  const Eigen::Matrix3d swap =
      Eigen::AngleAxisd(deg2rad(180.0), Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(
      camera_from_body(vc, wp, swap).linear().isApprox(vc.camera_from_virtual * swap, 1e-12));
  EXPECT_THROW(weak_perspective_depth_m(vc, {0.0, {0, 0}}), BadInput);
  EXPECT_THROW(camera_from_body(vc, {-1.0, {0, 0}}), BadInput);
  EXPECT_THROW(camera_from_body(vc, wp, 2.0 * swap), BadInput);
  EXPECT_THROW(camera_from_body(vc, wp, -swap), BadInput);  // a reflection
}

TEST(WeakPerspective, CropKeypointAndDepthGiveTheMetricPoint) {
  const VirtualCamera vc = make_virtual_camera(kVga, Box::from_center(60, 200, 70, 100));
  const Eigen::Vector3d p_c(-1.4, 0.1, 2.4);
  const Eigen::Vector2d n = (vc.to_crop(kVga.project(p_c)) - centre(vc)) / 48.0;
  const Eigen::Vector3d back = crop_point_to_camera(vc, n, vc.to_virtual(p_c).z());
  EXPECT_TRUE(back.isApprox(p_c, 1e-9)) << back.transpose();
  EXPECT_THROW(crop_point_to_camera(vc, n, 0.0), BadInput);
  EXPECT_THROW(crop_point_to_camera(vc, {std::nan(""), 0}, 2.0), BadInput);
}

}  // namespace
}  // namespace orient
