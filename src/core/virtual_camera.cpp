#include "orient/virtual_camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <string>

#include "orient/error.hpp"

namespace orient {
namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("VirtualCameraParams.") + field + " " + why);
}

// Rotation taking C's optical axis onto `ray` (unit) with the new x axis perpendicular to `down`.
Eigen::Matrix3d zero_roll_rotation(const Eigen::Vector3d& ray, const Eigen::Vector3d& down) {
  const Eigen::Vector3d x = down.cross(ray);
  if (x.norm() < 1e-9 * down.norm())
    throw BadInput("box", "the centre's ray is parallel to the down direction");
  Eigen::Matrix3d r;
  r.col(0) = x.normalized();
  r.col(2) = ray;
  r.col(1) = ray.cross(r.col(0));
  return r;
}

// 002 Eqs. 3-4: Rodrigues rotation in the plane of the optical axis and `ray` (unit).
Eigen::Matrix3d minimal_rotation(const Eigen::Vector3d& ray) {
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(ray);
  const double s = axis.norm();
  if (s == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(std::atan2(s, ray.z()), axis / s).toRotationMatrix();
}

Eigen::Vector3d pixel_ray(const PinholeCamera& k, double u, double v) {
  return {(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0};
}

void require_source_size(int width, int height, const VirtualCamera& vc, const char* what) {
  if (width != vc.source.width || height != vc.source.height)
    throw BadInput(what, std::to_string(width) + "x" + std::to_string(height) +
                             " is not the virtual camera's source size " +
                             std::to_string(vc.source.width) + "x" +
                             std::to_string(vc.source.height));
}

// Source depth z_C at the continuous pixel (u, v): bilinear when the 4 neighbours are valid and
// within max_step_m of each other, else the nearest pixel (0 outside the frame).
template <typename T>
float sample_depth(const cv::Mat& depth, float scale, float u, float v, float max_step_m) {
  const auto at = [&](int x, int y) -> float {
    if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) return 0.0f;
    return static_cast<float>(depth.ptr<T>(y)[x]) * scale;
  };
  // Also keeps the conversion to int defined for rays almost perpendicular to C's axis.
  if (!(u > -1.0f && v > -1.0f && u < static_cast<float>(depth.cols) &&
        v < static_cast<float>(depth.rows)))
    return 0.0f;
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const float ax = u - static_cast<float>(x0), ay = v - static_cast<float>(y0);
  const float z00 = at(x0, y0), z10 = at(x0 + 1, y0), z01 = at(x0, y0 + 1),
              z11 = at(x0 + 1, y0 + 1);
  const float lo = std::min({z00, z10, z01, z11}), hi = std::max({z00, z10, z01, z11});
  if (lo > 0.0f && hi - lo <= max_step_m)
    return (1 - ay) * ((1 - ax) * z00 + ax * z10) + ay * ((1 - ax) * z01 + ax * z11);
  return at(x0 + (ax >= 0.5f ? 1 : 0), y0 + (ay >= 0.5f ? 1 : 0));
}

// Eq. 12 for every crop pixel u': the source pixel H u' (CV_32FC2, far outside the source for rays
// behind C) and (H u')_3, the z in C of the crop pixel's ray (x', y', 1) in C' (CV_32FC1).
struct SourceMap {
  cv::Mat xy;
  cv::Mat ray_z;
};

SourceMap source_map(const VirtualCamera& vc) {
  const int d = vc.size_px();
  const Eigen::Matrix3d h = vc.homography();
  SourceMap m{cv::Mat(d, d, CV_32FC2), cv::Mat(d, d, CV_32FC1)};
  for (int j = 0; j < d; ++j) {
    auto* xy = m.xy.ptr<cv::Vec2f>(j);
    float* rz = m.ray_z.ptr<float>(j);
    Eigen::Vector3d q = h * Eigen::Vector3d(0.0, j, 1.0);
    for (int i = 0; i < d; ++i, q += h.col(0)) {
      xy[i] = q.z() > 0.0
                  ? cv::Vec2f(static_cast<float>(q.x() / q.z()), static_cast<float>(q.y() / q.z()))
                  : cv::Vec2f(-1e6f, -1e6f);
      rz[i] = static_cast<float>(q.z());
    }
  }
  return m;
}

template <typename T>
cv::Mat crop_depth(const cv::Mat& depth, float scale, const VirtualCamera& vc, float max_step_m) {
  const SourceMap m = source_map(vc);
  cv::Mat out(m.xy.size(), CV_32FC1);
  for (int j = 0; j < out.rows; ++j) {
    const auto* xy = m.xy.ptr<cv::Vec2f>(j);
    const float* rz = m.ray_z.ptr<float>(j);
    float* row = out.ptr<float>(j);
    for (int i = 0; i < out.cols; ++i) {
      // The point at z_C on the crop ray lies at z_C / (H u')_3 along C''s axis.
      const float z =
          rz[i] > 0.0f ? sample_depth<T>(depth, scale, xy[i][0], xy[i][1], max_step_m) : 0.0f;
      row[i] = z > 0.0f ? z / rz[i] : 0.0f;
    }
  }
  return out;
}

}  // namespace

void VirtualCameraParams::validate() const {
  require(crop_px >= 8 && crop_px <= 4096, "crop_px", "must be in [8, 4096] pixels");
  require(std::isfinite(margin) && margin >= 1.0 && margin <= 10.0, "margin", "must be in [1, 10]");
  require(rotation == VirtualRotation::zero_roll || rotation == VirtualRotation::minimal,
          "rotation", "must be zero_roll or minimal");
  require(fit == VirtualFit::corners || fit == VirtualFit::edge_midpoints, "fit",
          "must be corners or edge_midpoints");
  require(
      std::isfinite(depth_blend_step_m) && depth_blend_step_m >= 0.0 && depth_blend_step_m <= 1.0,
      "depth_blend_step_m", "must be in [0, 1] metres");
}

Eigen::Matrix3d VirtualCamera::homography() const {
  Eigen::Matrix3d k, k_virtual_inv;
  k << source.fx, 0, source.cx, 0, source.fy, source.cy, 0, 0, 1;
  k_virtual_inv << 1 / intrinsics.fx, 0, -intrinsics.cx / intrinsics.fx,  //
      0, 1 / intrinsics.fy, -intrinsics.cy / intrinsics.fy,               //
      0, 0, 1;
  return k * camera_from_virtual * k_virtual_inv;
}

Eigen::Vector2d VirtualCamera::to_source(const Eigen::Vector2d& crop_px) const {
  return source.project(camera_from_virtual * pixel_ray(intrinsics, crop_px.x(), crop_px.y()));
}

Eigen::Vector2d VirtualCamera::to_crop(const Eigen::Vector2d& source_px) const {
  return intrinsics.project(to_virtual(pixel_ray(source, source_px.x(), source_px.y())));
}

VirtualCamera make_virtual_camera(const PinholeCamera& camera, const Box& box,
                                  const VirtualCameraParams& params,
                                  const Eigen::Vector3d& down_c) {
  params.validate();
  camera.validate();
  if (!down_c.allFinite() || down_c.norm() == 0.0)
    throw InvalidParams("make_virtual_camera: down_c must be a finite non-zero vector");
  if (!(std::isfinite(box.x) && std::isfinite(box.y) && std::isfinite(box.w) &&
        std::isfinite(box.h)) ||
      box.empty())
    throw BadInput("box", "must have finite coordinates and a positive width and height");

  VirtualCamera vc;
  vc.source = camera;
  // Eq. 3: the box's centre; Eq. 4 (minimal) or the zero-roll construction for the rotation.
  const Eigen::Vector3d ray = pixel_ray(camera, box.cx(), box.cy()).normalized();
  vc.camera_from_virtual = params.rotation == VirtualRotation::minimal
                               ? minimal_rotation(ray)
                               : zero_roll_rotation(ray, down_c);
  // Eqs. 5-11: each corner's ray r in C' must land within the crop's half size d/2 of c' along x
  // and y: f' <= (d / 2) / |r_j / r_z|. (Eq. 11 as printed omits the division by the third row,
  // r_z, which Eq. 5 needs since it holds only up to scale.) The smallest candidate fits all four.
  // VirtualFit::edge_midpoints takes the edges' midpoints instead.
  static constexpr double kCorners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  static constexpr double kMidpoints[4][2] = {{0.5, 0}, {1, 0.5}, {0.5, 1}, {0, 0.5}};
  const auto virtual_ray = [&](const double* at) {
    return vc.to_virtual(pixel_ray(camera, box.x + at[0] * box.w, box.y + at[1] * box.h));
  };
  for (const auto& at : kCorners)
    if (!(virtual_ray(at).z() > 0.0))
      throw BadInput("box", "its corners do not all lie in front of the camera");
  double max_tan = 0.0;
  for (const auto& at : params.fit == VirtualFit::corners ? kCorners : kMidpoints) {
    const Eigen::Vector3d r = virtual_ray(at);
    max_tan = std::max({max_tan, std::abs(r.x() / r.z()), std::abs(r.y() / r.z())});
  }
  const int d = params.crop_px;
  const double f = 0.5 * d / (params.margin * max_tan);
  // Eq. 2, in PinholeCamera's pixel-centre coordinates: the crop spans [-0.5, d - 0.5].
  const double c = 0.5 * (d - 1);
  vc.intrinsics = {d, d, f, f, c, c};
  return vc;
}

VirtualCamera make_virtual_camera(const Camera& camera, const Box& box,
                                  const VirtualCameraParams& params) {
  camera.ground.validate();
  const Eigen::Vector3d down_c =
      camera.ground.ground_from_camera().linear().transpose() * -Eigen::Vector3d::UnitZ();
  return make_virtual_camera(camera.pinhole, box, params, down_c);
}

cv::Mat virtual_crop_image(const cv::Mat& image, const VirtualCamera& vc) {
  if (image.empty()) throw BadInput("image", "is empty");
  require_source_size(image.cols, image.rows, vc, "image");
  cv::Mat out;
  cv::remap(image, out, source_map(vc).xy, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar());
  return out;
}

cv::Mat virtual_crop_depth(const DepthFrame& frame, const VirtualCamera& vc,
                           const VirtualCameraParams& params) {
  params.validate();
  frame.validate();
  require_source_size(frame.width(), frame.height(), vc, "depth frame");
  const auto step = static_cast<float>(params.depth_blend_step_m);
  return frame.depth.type() == CV_16UC1
             ? crop_depth<std::uint16_t>(frame.depth, static_cast<float>(frame.depth_scale), vc,
                                         step)
             : crop_depth<float>(frame.depth, 1.0f, vc, step);
}

DepthFrame virtual_crop(const DepthFrame& frame, const VirtualCamera& vc,
                        const VirtualCameraParams& params) {
  DepthFrame out;
  out.number = frame.number;
  out.timestamp_s = frame.timestamp_s;
  out.depth = virtual_crop_depth(frame, vc, params);
  out.depth_scale = frame.depth_scale;
  if (!frame.colour.empty()) out.colour = virtual_crop_image(frame.colour, vc);
  if (frame.world_from_camera) {
    Eigen::Isometry3d t_cv = Eigen::Isometry3d::Identity();
    t_cv.linear() = vc.camera_from_virtual;
    out.world_from_camera = *frame.world_from_camera * t_cv;
  }
  return out;
}

double weak_perspective_depth_m(const VirtualCamera& vc, const WeakPerspective& wp) {
  if (!(std::isfinite(wp.scale) && wp.scale > 0.0))
    throw BadInput("weak perspective", "scale must be a positive number");
  return 2.0 * vc.focal_px() / (wp.scale * vc.size_px());
}

Eigen::Isometry3d camera_from_body(const VirtualCamera& vc, const WeakPerspective& wp,
                                   const Eigen::Matrix3d& virtual_from_body) {
  const double tz = weak_perspective_depth_m(vc, wp);
  if (!wp.translation.allFinite()) throw BadInput("weak perspective", "translation must be finite");
  if (!virtual_from_body.allFinite() ||
      !(virtual_from_body.transpose() * virtual_from_body)
           .isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      virtual_from_body.determinant() <= 0.0)
    throw BadInput("weak perspective", "virtual_from_body must be a rotation matrix");
  Eigen::Isometry3d virtual_body = Eigen::Isometry3d::Identity();
  virtual_body.linear() = virtual_from_body;
  virtual_body.translation() = Eigen::Vector3d(wp.translation.x(), wp.translation.y(), tz);
  Eigen::Isometry3d camera_virtual = Eigen::Isometry3d::Identity();
  camera_virtual.linear() = vc.camera_from_virtual;
  return camera_virtual * virtual_body;
}

Eigen::Vector3d crop_point_to_camera(const VirtualCamera& vc, const Eigen::Vector2d& normalised,
                                     double depth_m) {
  if (!(std::isfinite(depth_m) && depth_m > 0.0))
    throw BadInput("keypoint", "depth must be a positive number of metres");
  if (!normalised.allFinite()) throw BadInput("keypoint", "coordinates must be finite");
  const double half = 0.5 * vc.size_px();
  const Eigen::Vector2d px = normalised * half + Eigen::Vector2d::Constant(vc.intrinsics.cx);
  return vc.to_camera(vc.intrinsics.back_project(px.x(), px.y(), depth_m));
}

}  // namespace orient
