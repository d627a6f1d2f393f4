#include "position.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "orient/error.hpp"

namespace orient {
namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("PositionParams.") + field + " " + why);
}

bool fraction(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

}  // namespace

void PositionParams::validate() const {
  require(fraction(torso_left_rel) && fraction(torso_right_rel) && torso_left_rel < torso_right_rel,
          "torso_left_rel/torso_right_rel", "must satisfy 0 <= left < right <= 1");
  require(fraction(torso_top_rel) && fraction(torso_bottom_rel) && torso_top_rel < torso_bottom_rel,
          "torso_top_rel/torso_bottom_rel", "must satisfy 0 <= top < bottom <= 1");
  require(fraction(torso_centre_rel), "torso_centre_rel", "must be in [0, 1]");
  require(fraction(front_quantile), "front_quantile", "must be in [0, 1]");
  require(std::isfinite(background_margin_m) && background_margin_m > 0.0, "background_margin_m",
          "must be positive");
  require(std::isfinite(body_half_depth_m) && body_half_depth_m >= 0.0 && body_half_depth_m < 1.0,
          "body_half_depth_m", "must be in [0, 1) metres");
  require(std::isfinite(body_half_width_m) && body_half_width_m >= body_half_depth_m &&
              body_half_width_m < 1.0,
          "body_half_width_m", "must be in [body_half_depth_m, 1) metres");
  require(min_valid_pixels >= 1, "min_valid_pixels", "must be at least 1");
}

namespace detail {
namespace {

// The torso centre pixel, in the camera's convention: box edges lie on pixel borders while the
// camera puts pixel u's centre at u.
Eigen::Vector2d centre_pixel(const Box& box, const PositionParams& params) {
  return {box.cx() - 0.5, box.y + params.torso_centre_rel * box.h - 0.5};
}

// Horizontal direction (in G's floor plane) and horizontal length per unit depth of a pixel's ray.
std::pair<Eigen::Vector2d, double> horizontal_ray(const Camera& camera, const Eigen::Vector2d& px) {
  const Eigen::Vector3d ray_g = camera.ground.ground_from_camera().linear() *
                                camera.pinhole.back_project(px.x(), px.y(), 1.0);
  const double len = ray_g.head<2>().norm();
  return {ray_g.head<2>() / len, len};
}

}  // namespace

std::optional<double> torso_surface_depth(const DepthAccess& depth, const Camera& camera,
                                          const Box& box, const PositionParams& params,
                                          double near_limit_m) {
  const Box region{box.x + params.torso_left_rel * box.w, box.y + params.torso_top_rel * box.h,
                   (params.torso_right_rel - params.torso_left_rel) * box.w,
                   (params.torso_bottom_rel - params.torso_top_rel) * box.h};
  const cv::Rect r = region.to_rect(depth.width(), depth.height());
  // Horizontal distances from the camera (in G): a pitched camera's depth z shrinks up a
  // vertical body, its floor distance does not.
  const Eigen::Matrix3d rot = camera.ground.ground_from_camera().linear();
  const PinholeCamera& cam = camera.pinhole;
  std::vector<float> d;
  d.reserve(static_cast<std::size_t>(r.area()));
  for (int y = r.y; y < r.y + r.height; ++y) {
    const double b = (y - cam.cy) / cam.fy;
    for (int x = r.x; x < r.x + r.width; ++x) {
      const float z = depth.at_unchecked(x, y);
      if (!(z > 0.0f) || z < near_limit_m) continue;
      const double a = (x - cam.cx) / cam.fx;
      const double gx = z * (rot(0, 0) * a + rot(0, 1) * b + rot(0, 2));
      const double gy = z * (rot(1, 0) * a + rot(1, 1) * b + rot(1, 2));
      // Squared (metres: no overflow guard): the order, the quantile and the count below need
      // no square root per pixel.
      d.push_back(static_cast<float>(gx * gx + gy * gy));
    }
  }
  if (static_cast<int>(d.size()) < params.min_valid_pixels) return std::nullopt;
  // A low quantile, not the minimum, so a few stray near pixels do not move the front; and not a
  // median, which would slide back along an oblique body.
  const auto q = d.begin() + static_cast<std::ptrdiff_t>(params.front_quantile * (d.size() - 1));
  std::nth_element(d.begin(), q, d.end());
  const double front = std::sqrt(static_cast<double>(*q));
  const double far_m = front + params.background_margin_m;
  const auto far2 = static_cast<float>(far_m * far_m);
  const auto person = std::count_if(d.begin(), d.end(), [far2](float v) { return v <= far2; });
  if (person < params.min_valid_pixels) return std::nullopt;
  return front / horizontal_ray(camera, centre_pixel(box, params)).second;
}

}  // namespace detail

std::optional<double> torso_surface_depth_m(const DepthFrame& frame, const Camera& camera,
                                            const Box& box, const PositionParams& params) {
  params.validate();
  camera.validate();
  frame.validate("depth frame");
  if (box.empty()) return std::nullopt;
  return detail::torso_surface_depth(detail::DepthAccess(frame), camera, box, params);
}

Eigen::Vector3d torso_centre_g(const Box& box, double surface_depth_m, const Camera& camera,
                               const PositionParams& params) {
  params.validate();
  camera.validate();
  if (!(std::isfinite(surface_depth_m) && surface_depth_m > 0.0))
    throw InvalidParams("torso_centre_g: surface_depth_m must be positive, got " +
                        std::to_string(surface_depth_m));
  // Half the body's depth, from its visible half width (PositionParams).
  const double a = params.body_half_width_m, b = params.body_half_depth_m;
  double half_depth = b;
  // Only a side border cuts the width; a head cut by the top leaves it.
  if (box.x > 0.5 && box.right() < camera.pinhole.width - 0.5) {
    const double w = 0.5 * box.w * surface_depth_m / camera.pinhole.fx;
    half_depth = std::sqrt(std::clamp(a * a + b * b - w * w, b * b, a * a));
  }
  const Eigen::Vector2d px = detail::centre_pixel(box, params);
  Eigen::Vector3d p =
      camera.ground.to_ground(camera.pinhole.back_project(px.x(), px.y(), surface_depth_m));
  // The body's axis is vertical: the step behind the surface is horizontal, away from the camera.
  p.head<2>() += half_depth * detail::horizontal_ray(camera, px).first;
  return p;
}

std::optional<Eigen::Vector3d> estimate_position(const DepthFrame& frame, const Camera& camera,
                                                 const Box& box, const PositionParams& params) {
  const std::optional<double> z = torso_surface_depth_m(frame, camera, box, params);
  if (!z) return std::nullopt;
  return torso_centre_g(box, *z, camera, params);
}

}  // namespace orient
