#pragma once
// Test support: tiny ray-cast depth scenes (a floor, walls, poles, boxes and person-like bodies:
// ellipsoid head, elliptic-cylinder torso, rounded shoulders, arms and legs) with each person's
// ground-truth upper-body box read from the rendered pixels, as docs/formats.md defines it (head,
// neck, shoulders, torso and upper arms; forearms left out). Good enough to exercise the
// detector's and tracker's mechanics; the shipped model is trained on the simulator's frames.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "orient/angles.hpp"
#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"

namespace orient::synth {

enum class Kind { ellipsoid, cylinder, box, plane };

/// One solid in G. Ellipsoid/box: centre c, semi-axes/half-extents r in the solid's frame
/// (rotated by yaw about z). Cylinder: vertical, elliptic, axis through c.xy, semi-axes r.x, r.y,
/// from height z0 to z1. Plane: points p with n.p = offset.
struct Solid {
  Kind kind = Kind::ellipsoid;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Ones();
  double yaw_rad = 0.0;
  double z0 = 0.0, z1 = 0.0;
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  int owner = 0;            ///< 0 = scene, k = person k
  bool upper_body = false;  ///< counts for the person's upper-body box
};

struct Scene {
  std::vector<Solid> solids;
  int persons = 0;
};

/// The test camera: f = 262.5 px at 320x240 (a Kinect's 525 at 640x480), 1.2 m high, level.
inline Camera camera(int width = 320, int height = 240, double height_m = 1.2,
                     double pitch_deg = 0.0) {
  Camera c;
  const double f = 525.0 * width / 640.0;
  c.pinhole = {width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0};
  c.ground = {height_m, pitch_deg};
  c.height_given = true;
  return c;
}

inline void add_floor(Scene& s) {
  Solid p;
  p.kind = Kind::plane;
  p.n = Eigen::Vector3d::UnitZ();
  s.solids.push_back(p);
}

/// A wall facing the camera at distance y_m.
inline void add_wall(Scene& s, double y_m) {
  Solid p;
  p.kind = Kind::plane;
  p.n = Eigen::Vector3d::UnitY();
  p.offset = y_m;
  s.solids.push_back(p);
}

inline void add_pole(Scene& s, double x, double y, double radius_m = 0.05, double top_m = 2.6) {
  Solid p;
  p.kind = Kind::cylinder;
  p.c = {x, y, 0.0};
  p.r = {radius_m, radius_m, 0.0};
  p.z1 = top_m;
  s.solids.push_back(p);
}

/// A box standing on the floor, half extents (hx, hy) and height height_m.
inline void add_box(Scene& s, double x, double y, double hx, double hy, double height_m,
                    double yaw_deg = 0.0) {
  Solid b;
  b.kind = Kind::box;
  b.c = {x, y, 0.5 * height_m};
  b.r = {hx, hy, 0.5 * height_m};
  b.yaw_rad = deg2rad(yaw_deg);
  s.solids.push_back(b);
}

/// A standing person whose torso axis is at (x, y) in G, chest facing alpha_deg
/// (docs/formats.md: 0 = facing the camera). `scale` scales every length; `arm_swing_m` moves
/// the right arm forward and the left arm back. Returns the person's owner id.
inline int add_person(Scene& s, double x, double y, double alpha_deg = 0.0, double scale = 1.0,
                      double arm_swing_m = 0.0) {
  const int owner = ++s.persons;
  const double a = deg2rad(alpha_deg);
  // The body's axes in G: along the shoulder line, and the direction the chest faces.
  const Eigen::Vector2d lateral(std::cos(a), std::sin(a));
  const Eigen::Vector2d facing(std::sin(a), -std::cos(a));
  const auto at = [&](double side, double forward, double z) {
    const Eigen::Vector2d p = Eigen::Vector2d(x, y) + scale * (side * lateral + forward * facing);
    return Eigen::Vector3d(p.x(), p.y(), scale * z);
  };
  const auto cylinder = [&](double side, double forward, double ra, double rb, double z0, double z1,
                            bool upper) {
    Solid c;
    c.kind = Kind::cylinder;
    c.c = at(side, forward, 0.0);
    c.r = {scale * ra, scale * rb, 0.0};
    c.yaw_rad = a;
    c.z0 = scale * z0;
    c.z1 = scale * z1;
    c.owner = owner;
    c.upper_body = upper;
    s.solids.push_back(c);
  };
  const auto ellipsoid = [&](double z, double rx, double ry, double rz) {
    Solid e;
    e.kind = Kind::ellipsoid;
    e.c = at(0.0, 0.0, z);
    e.r = scale * Eigen::Vector3d(rx, ry, rz);
    e.yaw_rad = a;
    e.owner = owner;
    e.upper_body = true;
    s.solids.push_back(e);
  };
  cylinder(-0.1, 0.0, 0.07, 0.07, 0.0, 0.9, false);  // legs
  cylinder(0.1, 0.0, 0.07, 0.07, 0.0, 0.9, false);
  cylinder(0.0, 0.0, 0.17, 0.11, 0.9, 1.42, true);     // torso
  ellipsoid(1.40, 0.21, 0.11, 0.07);                   // shoulders
  cylinder(0.0, 0.0, 0.055, 0.055, 1.42, 1.56, true);  // neck
  ellipsoid(1.655, 0.08, 0.1, 0.11);                   // head, top at 1.765
  for (int side : {-1, 1}) {
    const double swing = side * arm_swing_m / scale;
    cylinder(side * 0.215, swing * 0.5, 0.045, 0.045, 1.12, 1.42, true);  // upper arm
    cylinder(side * 0.215, swing, 0.04, 0.04, 0.85, 1.12, false);         // forearm
  }
  return owner;
}

namespace detail {

inline double first_root(double qa, double qb, double qc) {
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0 || qa <= 0.0) return std::numeric_limits<double>::infinity();
  const double sq = std::sqrt(disc);
  const double t0 = (-qb - sq) / (2.0 * qa), t1 = (-qb + sq) / (2.0 * qa);
  if (t0 > 1e-9) return t0;
  if (t1 > 1e-9) return t1;
  return std::numeric_limits<double>::infinity();
}

/// Ray o + t d (G); t of the first hit or +inf.
inline double intersect(const Solid& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double inf = std::numeric_limits<double>::infinity();
  if (s.kind == Kind::plane) {
    const double den = s.n.dot(d);
    if (std::abs(den) < 1e-12) return inf;
    const double t = (s.offset - s.n.dot(o)) / den;
    return t > 1e-9 ? t : inf;
  }
  const Eigen::Matrix3d to_local =
      Eigen::AngleAxisd(-s.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d ol = to_local * (o - s.c), dl = to_local * d;
  if (s.kind == Kind::ellipsoid) {
    const Eigen::Vector3d os = ol.cwiseQuotient(s.r), ds = dl.cwiseQuotient(s.r);
    return first_root(ds.squaredNorm(), 2.0 * os.dot(ds), os.squaredNorm() - 1.0);
  }
  if (s.kind == Kind::cylinder) {
    const double ox = ol.x() / s.r.x(), oy = ol.y() / s.r.y();
    const double dx = dl.x() / s.r.x(), dy = dl.y() / s.r.y();
    double best = inf;
    const double t =
        first_root(dx * dx + dy * dy, 2.0 * (ox * dx + oy * dy), ox * ox + oy * oy - 1.0);
    if (std::isfinite(t)) {
      const double z = ol.z() + t * dl.z();
      if (z >= s.z0 && z <= s.z1) best = t;
    }
    for (double zc : {s.z0, s.z1}) {
      if (std::abs(dl.z()) < 1e-12) continue;
      const double tc = (zc - ol.z()) / dl.z();
      const double x = ox + tc * dx, y = oy + tc * dy;
      if (tc > 1e-9 && x * x + y * y <= 1.0) best = std::min(best, tc);
    }
    return best;
  }
  double t0 = -inf, t1 = inf;  // box: slabs
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dl(k)) < 1e-12) {
      if (std::abs(ol(k)) > s.r(k)) return inf;
      continue;
    }
    double a = (-s.r(k) - ol(k)) / dl(k), b = (s.r(k) - ol(k)) / dl(k);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return inf;
  if (t0 > 1e-9) return t0;
  return t1 > 1e-9 ? t1 : inf;
}

/// Pixel rectangle that can see the solid (the whole image for planes or solids behind or
/// around the camera).
inline cv::Rect screen_rect(const Solid& s, const Camera& cam) {
  const cv::Rect full(0, 0, cam.pinhole.width, cam.pinhole.height);
  if (s.kind == Kind::plane) return full;
  Eigen::Vector3d lo, hi;
  const double rxy = std::max(s.r.x(), s.r.y()) * (s.kind == Kind::box ? std::sqrt(2.0) : 1.0);
  if (s.kind == Kind::cylinder) {
    lo = {s.c.x() - rxy, s.c.y() - rxy, s.z0};
    hi = {s.c.x() + rxy, s.c.y() + rxy, s.z1};
  } else {
    const double rz = s.r.z();
    lo = {s.c.x() - rxy, s.c.y() - rxy, s.c.z() - rz};
    hi = {s.c.x() + rxy, s.c.y() + rxy, s.c.z() + rz};
    if (s.kind == Kind::ellipsoid) {
      const double rmax = s.r.maxCoeff();
      lo = s.c - Eigen::Vector3d::Constant(rmax);
      hi = s.c + Eigen::Vector3d::Constant(rmax);
    }
  }
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d g((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d pc = cam.ground.to_camera(g);
    if (pc.z() < 0.05) return full;
    const Eigen::Vector2d uv = cam.pinhole.project(pc);
    u0 = std::min(u0, uv.x());
    u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y());
    v1 = std::max(v1, uv.y());
  }
  const cv::Rect r(
      cv::Point(static_cast<int>(std::floor(u0)) - 1, static_cast<int>(std::floor(v0)) - 1),
      cv::Point(static_cast<int>(std::ceil(u1)) + 2, static_cast<int>(std::ceil(v1)) + 2));
  return r & full;
}

}  // namespace detail

struct Noise {
  double hole_fraction = 0.0;  ///< share of pixels (uniformly at random) with no reading
  double sigma_m = 0.0;        ///< Gaussian depth noise
  unsigned seed = 1;
};

struct Rendered {
  DepthFrame frame;          ///< CV_16UC1, 1 mm per unit
  std::vector<Box> persons;  ///< person k's upper-body box at [k - 1]; empty when unseen
  cv::Mat owner;             ///< CV_32SC1 owner id per pixel
};

inline Rendered render(const Scene& scene, const Camera& cam, const Noise& noise = {},
                       double timestamp_s = 0.0) {
  const int w = cam.pinhole.width, h = cam.pinhole.height;
  cv::Mat1d z(h, w, std::numeric_limits<double>::infinity());
  cv::Mat1i owner(h, w, 0);
  cv::Mat1b upper(h, w, std::uint8_t{0});
  const Eigen::Matrix3d r = cam.ground.ground_from_camera().linear();
  const Eigen::Vector3d o(0.0, 0.0, cam.ground.height_m);
  for (const Solid& s : scene.solids) {
    const cv::Rect rect = detail::screen_rect(s, cam);
    for (int v = rect.y; v < rect.y + rect.height; ++v)
      for (int u = rect.x; u < rect.x + rect.width; ++u) {
        // Direction with unit optical-axis component: t is the depth along z.
        const Eigen::Vector3d dc((u - cam.pinhole.cx) / cam.pinhole.fx,
                                 (v - cam.pinhole.cy) / cam.pinhole.fy, 1.0);
        const double t = detail::intersect(s, o, r * dc);
        if (t < z(v, u)) {
          z(v, u) = t;
          owner(v, u) = s.owner;
          upper(v, u) = s.upper_body;
        }
      }
  }
  std::mt19937 rng(noise.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Rendered out;
  out.frame.timestamp_s = timestamp_s;
  out.frame.depth_scale = 0.001;
  out.frame.depth = cv::Mat(h, w, CV_16UC1, cv::Scalar(0));
  std::vector<cv::Rect> boxes(static_cast<std::size_t>(scene.persons));
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int k = owner(v, u);
      if (k > 0 && upper(v, u)) boxes[static_cast<std::size_t>(k - 1)] |= cv::Rect(u, v, 1, 1);
      double d = z(v, u);
      if (!std::isfinite(d) || d > 60.0) continue;
      if (noise.sigma_m > 0.0) d += noise.sigma_m * gauss(rng);
      if (noise.hole_fraction > 0.0 && uni(rng) < noise.hole_fraction) continue;
      out.frame.depth.at<std::uint16_t>(v, u) = cv::saturate_cast<std::uint16_t>(d * 1000.0);
    }
  out.owner = owner;
  for (const cv::Rect& b : boxes)
    out.persons.push_back(b.area() > 0
                              ? Box{static_cast<double>(b.x), static_cast<double>(b.y),
                                    static_cast<double>(b.width), static_cast<double>(b.height)}
                              : Box{});
  return out;
}

/// The visible ground-truth boxes of a rendering.
inline std::vector<Box> visible(const std::vector<Box>& boxes) {
  std::vector<Box> out;
  for (const Box& b : boxes)
    if (!b.empty()) out.push_back(b);
  return out;
}

/// A random training scene: a floor, sometimes a wall, distractors (a pole, a tall cabinet, a
/// low box), and `persons` people at random places, orientations and sizes.
inline Scene random_scene(std::mt19937& rng, int persons) {
  std::uniform_real_distribution<double> x(-1.6, 1.6), y(1.0, 4.5), alpha(-180.0, 180.0),
      scale(0.93, 1.07), swing(-0.15, 0.15), uni(0.0, 1.0);
  Scene s;
  add_floor(s);
  if (uni(rng) < 0.7) add_wall(s, 4.8 + 1.2 * uni(rng));
  for (int k = 0; k < persons; ++k) {
    // Inside the view (|x| < 0.55 y: the torso's centre is seen), people apart from each other.
    const double py = y(rng);
    const double lateral = persons == 1 ? 2.0 * uni(rng) - 1.0 : -1.0 + 2.0 * k / (persons - 1);
    add_person(s, 0.55 * py * lateral, py, alpha(rng), scale(rng), swing(rng));
  }
  if (uni(rng) < 0.8) add_pole(s, x(rng), y(rng), 0.04 + 0.06 * uni(rng));
  if (uni(rng) < 0.6) add_box(s, x(rng), y(rng), 0.25, 0.2, 1.5 + 0.4 * uni(rng), alpha(rng));
  if (uni(rng) < 0.6) add_box(s, x(rng), y(rng), 0.3, 0.3, 0.5 + 0.4 * uni(rng), alpha(rng));
  return s;
}

}  // namespace orient::synth
