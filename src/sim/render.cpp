#include "orient/sim/render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw InvalidParams(fmt::format("RenderParams::{} {}", field, why));
}

[[noreturn]] void bad_solid(std::size_t index, const std::string& why) {
  throw std::invalid_argument(fmt::format("solid {}: {}", index, why));
}

// --- Textures ----------------------------------------------------------------------------------

// Where a surface point lies on its solid: `unit` in the solid's normalised frame (unit sphere or
// cube for ellipsoids and boxes), `metric` in metres along the solid's right, forward, up axes;
// footprint_m is the size of the pixel on the surface.
struct TexPoint {
  Eigen::Vector3d unit;
  Eigen::Vector3d metric;
  double footprint_m = 0.0;
};

// How much of a pattern of `per_m` cycles per metre a pixel of footprint_m resolves: finer
// patterns fade to their mean instead of aliasing into noise. (Textures use frequencies, not
// periods: they run per pixel, and a division costs several multiplications.)
double resolved(double per_m, double footprint_m) {
  return std::clamp(1.5 - 2.0 * footprint_m * per_m, 0.0, 1.0);
}

cv::Vec3f to_vec3f(const cv::Vec3b& c) { return {float(c[0]), float(c[1]), float(c[2])}; }
cv::Vec3f mix(const cv::Vec3f& a, const cv::Vec3f& b, double w) {
  const float f = static_cast<float>(std::clamp(w, 0.0, 1.0));
  return a * (1.0f - f) + b * f;
}
// 1 inside the ellipse of centre (cx, cz) and half-axes (rx, rz), 0 outside, a soft rim between.
double blob(double x, double z, double cx, double cz, double rx, double rz, double soft = 0.25) {
  const double dx = (x - cx) / rx, dz = (z - cz) / rz;
  const double r = std::sqrt(dx * dx + dz * dz);
  return std::clamp((1.0 + soft - r) / (2.0 * soft), 0.0, 1.0);
}
// A smooth periodic wave of period 1 in [-1, 1] (1 at integers), made of parabolas: a textures'
// stand-in for cos(2 pi x) at a fraction of its cost.
double wave(double x) {
  // Distance to the nearest integer, 0..0.5, by truncation: std::floor is a library call on
  // baseline x86-64, and this runs per pixel. Callers pass only resolved patterns, i.e. points
  // near the camera, so |x| stays far below the int64 range.
  const double r = static_cast<double>(static_cast<std::int64_t>(x + 0.5));
  const double p = std::abs(x - (r > x + 0.5 ? r - 1.0 : r));
  // 1 - 16 p^2 up to p = 1/4, then its mirror image below zero; branch-free, as stripes are
  // crossed at random from pixel to pixel.
  const double m = std::min(p, 0.5 - p);
  return std::copysign(1.0 - 16.0 * m * m, 0.25 - p);
}
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// How much of the head at unit-sphere point q (x right, y forward, z up) is hair: the crown, the
// back down to the nape, the sides above the ears; the face below a hairline is bare.
double hair_cover(const Eigen::Vector3d& q) {
  const double front = smoothstep(-0.35, 0.15, q.y());  // 0 at the back, 1 on the face side
  const double hairline_front = 0.52 + 0.25 * q.x() * q.x();
  const double hairline = front * hairline_front + (1.0 - front) * -0.55;
  return smoothstep(hairline - 0.06, hairline + 0.06, q.z());
}

// The face on the front (+y) of an ellipsoid head, drawn in the frontal projection (q.x, q.z):
// a luminance layout a face detector recognises (dark brows and eye sockets over a bright nose
// bridge and cheeks, a dark mouth), with skin from `skin` and hair from `hair`.
cv::Vec3f face_bgr(const Eigen::Vector3d& q, const cv::Vec3f& skin, const cv::Vec3f& hair) {
  const double x = q.x(), z = q.z(), ax = std::abs(x);
  cv::Vec3f c = skin;
  if (q.y() > 0.0) {
    const double on_face = smoothstep(0.0, 0.35, q.y());
    double shade = 1.0;
    // Cheek and chin falloff (the sides and the jaw are a little darker).
    shade -= 0.12 * smoothstep(0.55, 0.95, ax) + 0.10 * (1.0 - smoothstep(-0.9, -0.62, z));
    // Eye sockets: the dark band a detector looks for.
    shade -= 0.45 * blob(ax, z, 0.40, 0.12, 0.30, 0.17, 0.4);
    // The nose: shaded sides, a bright bridge and tip, dark nostrils.
    shade -= 0.18 * blob(ax, z, 0.16, -0.18, 0.07, 0.22, 0.5);
    shade += 0.10 * blob(x, z, 0.0, -0.05, 0.08, 0.30, 0.5);
    shade -= 0.35 * blob(ax, z, 0.09, -0.36, 0.06, 0.04, 0.5);
    // Below the mouth and the chin's crease.
    shade -= 0.12 * blob(x, z, 0.0, -0.72, 0.25, 0.06, 0.6);
    c = skin * static_cast<float>(1.0 + on_face * (shade - 1.0));
    // Dark skin keeps the layout by sheen: highlights on the forehead, the nose bridge and the
    // cheekbones, and a less glaring sclera (bright eyes in a dark face defeat the detector).
    const double lum = (0.114 * skin[0] + 0.587 * skin[1] + 0.299 * skin[2]) / 255.0;
    const double sheen = 0.5 * blob(x, z, 0.0, 0.4, 0.45, 0.14, 0.5) +
                         0.8 * blob(x, z, 0.0, -0.02, 0.07, 0.25, 0.5) +
                         0.7 * blob(ax, z, 0.42, -0.17, 0.2, 0.12, 0.5);
    c += cv::Vec3f::all(static_cast<float>(on_face * sheen * 100.0 * std::max(0.0, 0.7 - lum)));
    // Eyes: a sclera with a dark iris and a dark upper lid.
    const cv::Vec3f sclera(225, 230, 235), iris(30, 35, 45);
    const double white = 0.9 * std::clamp(lum / 0.55, 0.3, 1.0);
    for (const double side : {-1.0, 1.0}) {
      const double ex = side * 0.40, ez = 0.12;
      c = mix(c, sclera, on_face * white * blob(x, z, ex, ez, 0.19, 0.07, 0.2));
      c = mix(c, iris, on_face * blob(x, z, ex, ez, 0.075, 0.075, 0.2));
      c = mix(c, iris, on_face * 0.8 * blob(x, z, ex, ez + 0.065, 0.2, 0.025, 0.4));
      // Brows: arched hair-coloured bars.
      const double bz = 0.31 - 0.12 * (ax - 0.40) * (ax - 0.40);
      c = mix(c, hair, on_face * 0.95 * blob(x, z, side * 0.41, bz, 0.24, 0.045, 0.35));
    }
    // Mouth: darkened red lips with a dark line between them.
    const cv::Vec3f lips = mix(skin, cv::Vec3f(60, 50, 150), 0.45) * 0.7f;
    c = mix(c, lips, on_face * blob(x, z, 0.0, -0.54, 0.30, 0.075, 0.3));
    c = mix(c, cv::Vec3f(25, 20, 40), on_face * blob(x, z, 0.0, -0.54, 0.27, 0.02, 0.4));
  }
  return mix(c, hair, hair_cover(q));
}

// Base colour (BGR, 0..255, before lighting) of a surface point.
cv::Vec3f texture_bgr(const Material& m, const TexPoint& tp) {
  const cv::Vec3f c1 = to_vec3f(m.colour_bgr), c2 = to_vec3f(m.colour2_bgr);
  const Eigen::Vector3d& p = tp.metric;
  switch (m.texture) {
    case Texture::plain:
      break;
    case Texture::face:
      return face_bgr(tp.unit, c1, c2);
    case Texture::hair:
      return mix(c1, c2, hair_cover(tp.unit));
    case Texture::fabric: {
      // Stripes 25 mm apart across the up axis and an 8 mm weave.
      constexpr double kStripes = 1.0 / 0.025, kWeave = 1.0 / 0.008;  // per metre
      const double stripes = resolved(kStripes, tp.footprint_m);
      const double weave = resolved(kWeave, tp.footprint_m);
      const double s = stripes > 0.0 ? 0.5 + 0.5 * stripes * wave(p.z() * kStripes) : 0.5;
      const double w = weave > 0.0 ? weave * wave(p.x() * kWeave) * wave(p.z() * kWeave) : 0.0;
      return mix(c1, c2, 0.2 * s) * static_cast<float>(1.0 + 0.05 * w);
    }
    case Texture::wood: {
      // Grain lines 30 mm apart along the right axis, wavy so they do not look ruled, darker
      // in narrow bands.
      constexpr double kGrain = 1.0 / 0.03, kGrainMean = 0.325;  // per metre; mean of `grain`
      const double detail = resolved(kGrain, tp.footprint_m);
      if (detail == 0.0) return mix(c1, c2, 0.35 * kGrainMean);
      const double cycles = (p.y() + p.z()) * kGrain + 0.3 * wave(1.1 * p.x() + 2.0 * p.y());
      const double g = 0.5 + 0.5 * wave(cycles), grain = g * g * g;
      return mix(c1, c2, 0.35 * (kGrainMean + detail * (grain - kGrainMean)));
    }
  }
  return c1;
}

// --- Geometry ----------------------------------------------------------------------------------
//
// Each solid is prepared once per camera pose into its "ray space", where its intersection is
// cheapest: the unit sphere (ellipsoid), the cube [-1, 1]^3 (box), W translated to p0 (capsule,
// plane). A ray is o + t * d with o and d in that space; the renderer makes d z = 1 in C, so t is
// the depth itself.

struct Prepared {
  Shape shape = Shape::ellipsoid;  // a round cone one of whose spheres holds the other: ellipsoid
  const Primitive* solid = nullptr;
  Matrix3d to_local = Matrix3d::Identity();  // linear part W -> ray space
  Vector3d origin_w = Vector3d::Zero();      // W point mapped to the ray-space origin
  Vector3d o = Vector3d::Zero();             // the ray origin in ray space
  bool contains_origin = false;              // the ray origin is inside the solid
  // Round cone (capsule) constants; notation of Inigo Quilez's round-cone intersector.
  Vector3d ba = Vector3d::Zero();
  double ra = 0, rb = 0, rr = 0, m0 = 0, m1 = 0, m5 = 0, m7 = 0, d2 = 0, k0 = 0, len = 0;
  double sin_phi = 0;
  // Box: the faces the ray origin sees (axis, side), and the unit W normal of each face.
  int faces = 0;
  int face_axis[3] = {0, 0, 0};
  double face_side[3] = {0, 0, 0};
  Vector3d face_normal[3][2];
  // Plane: unit normal and n . (p0 - o).
  Vector3d n = Vector3d::UnitZ();
  double num = 0;
  // Texture frame of capsules and planes: rows are the solid's unit right, forward and up axes in
  // W. Ellipsoids and boxes texture in ray space scaled by their semi-axes extent_m (metres).
  Matrix3d tex_axes = Matrix3d::Identity();
  Vector3d extent_m = Vector3d::Ones();
};

// Ray-space data that does not depend on the ray origin.
Prepared prepare_shape(const Primitive& s, std::size_t index) {
  Prepared p;
  p.solid = &s;
  p.shape = s.shape;
  if (!s.p0.allFinite() || !s.p1.allFinite() || !s.axes.allFinite() || !std::isfinite(s.r0) ||
      !std::isfinite(s.r1))
    bad_solid(index, "has a non-finite value");
  switch (s.shape) {
    case Shape::ellipsoid:
    case Shape::box: {
      for (int i = 0; i < 3; ++i) {
        p.extent_m[i] = s.axes.col(i).norm();
        if (!(p.extent_m[i] > 0.0)) bad_solid(index, fmt::format("axis {} has zero length", i));
      }
      const double det = s.axes.determinant();
      if (!(std::abs(det) > 1e-12 * p.extent_m.prod()))
        bad_solid(index, "axes are linearly dependent");
      p.to_local = s.axes.inverse();
      p.origin_w = s.p0;
      for (int i = 0; i < 3; ++i) {
        p.face_normal[i][1] = p.to_local.row(i).transpose().normalized();
        p.face_normal[i][0] = -p.face_normal[i][1];
      }
      break;
    }
    case Shape::capsule: {
      if (s.r0 < 0.0 || s.r1 < 0.0 || std::max(s.r0, s.r1) <= 0.0)
        bad_solid(index, "capsule radii must be >= 0 and not both 0");
      const Vector3d ba = s.p1 - s.p0;
      const double len = ba.norm();
      if (len <= std::abs(s.r0 - s.r1)) {  // one sphere holds the other: that sphere alone
        const bool first = s.r0 >= s.r1;
        const double r = first ? s.r0 : s.r1;
        p.shape = Shape::ellipsoid;
        p.origin_w = first ? s.p0 : s.p1;
        p.to_local = Matrix3d::Identity() / r;
        p.extent_m.setConstant(r);
        break;
      }
      p.origin_w = s.p0;
      p.ba = ba;
      p.ra = s.r0;
      p.rb = s.r1;
      p.rr = s.r0 - s.r1;
      p.m0 = ba.squaredNorm();
      p.d2 = p.m0 - p.rr * p.rr;
      p.len = len;
      p.sin_phi = p.rr / len;
      // Texture frame: up along the axis, right from axes.col(0) made orthogonal to it.
      const Vector3d up = ba / len;
      Vector3d right = s.axes.col(0) - up * up.dot(s.axes.col(0));
      if (right.norm() < 1e-9) right = up.unitOrthogonal();
      right.normalize();
      p.tex_axes.row(0) = right.transpose();
      p.tex_axes.row(1) = up.cross(right).transpose();
      p.tex_axes.row(2) = up.transpose();
      break;
    }
    case Shape::plane: {
      const double norm = s.axes.col(2).norm();
      if (!(norm > 0.0)) bad_solid(index, "plane normal axes.col(2) is zero");
      p.n = s.axes.col(2) / norm;
      p.origin_w = s.p0;
      // Texture frame: right from axes.col(0) in the plane, forward out of it, and "up" (the
      // axis stripes run across) in the plane.
      Vector3d right = s.axes.col(0) - p.n * p.n.dot(s.axes.col(0));
      if (right.norm() < 1e-9) right = p.n.unitOrthogonal();
      right.normalize();
      p.tex_axes.row(0) = right.transpose();
      p.tex_axes.row(1) = p.n.transpose();
      p.tex_axes.row(2) = right.cross(p.n).transpose();
      break;
    }
  }
  return p;
}

// Completes `p` for rays starting at `ray_origin_w`.
void set_ray_origin(Prepared& p, const Vector3d& ray_origin_w) {
  const Vector3d rel = ray_origin_w - p.origin_w;
  switch (p.shape) {
    case Shape::ellipsoid:
      p.o = p.to_local * rel;
      p.contains_origin = p.o.squaredNorm() <= 1.0;
      break;
    case Shape::box:
      p.o = p.to_local * rel;
      p.contains_origin = p.o.cwiseAbs().maxCoeff() <= 1.0;
      p.faces = 0;
      for (int i = 0; i < 3; ++i)
        if (std::abs(p.o[i]) > 1.0) {
          p.face_axis[p.faces] = i;
          p.face_side[p.faces++] = p.o[i] > 0.0 ? 1.0 : -1.0;
        }
      break;
    case Shape::capsule: {
      p.o = rel;
      p.m1 = p.ba.dot(rel);
      p.m5 = rel.squaredNorm();
      p.m7 = (rel - p.ba).squaredNorm();
      p.k0 = p.d2 * p.m5 - p.m1 * p.m1 + 2.0 * p.m1 * p.rr * p.ra - p.m0 * p.ra * p.ra;
      // Inside the hull: in either sphere or within the body's slanted wall.
      const double h = p.m1 / p.len;
      const double q = std::sqrt(std::max(0.0, p.m5 - h * h));
      const double cos_phi = std::sqrt(1.0 - p.sin_phi * p.sin_phi);
      const bool in_body = h >= p.ra * p.sin_phi && h <= p.len + p.rb * p.sin_phi &&
                           q * cos_phi + h * p.sin_phi <= p.ra;
      p.contains_origin = p.m5 <= p.ra * p.ra || p.m7 <= p.rb * p.rb || in_body;
      break;
    }
    case Shape::plane:
      p.o = rel;
      p.num = -p.n.dot(rel);
      p.contains_origin = p.num == 0.0;  // the optical centre lies in the plane
      break;
  }
}

// Entry of o + t d into the unit sphere for an origin outside it (|o| > 1), or kInf.
inline double hit_sphere(const Vector3d& o, const Vector3d& d) {
  const double od = o.dot(d);
  if (od >= 0.0) return kInf;
  const double c = o.squaredNorm() - 1.0;
  const double disc = od * od - d.squaredNorm() * c;
  if (disc < 0.0) return kInf;
  return c / (std::sqrt(disc) - od);  // the smaller root, without cancellation
}

// Entry into the cube [-1, 1]^3 for an origin outside it, or kInf. The entry lies on one of the
// (at most three) faces the origin sees; the ray meets face `side` of axis i at
// t = (side - o_i) / d_i, inside it when |o_j d_i + (side - o_i) d_j| <= |d_i| for the other axes
// j, which needs no division until the face is found.
inline double hit_cube(const Prepared& p, const Vector3d& d) {
  const Vector3d& o = p.o;
  for (int f = 0; f < p.faces; ++f) {
    const int i = p.face_axis[f], j = i == 2 ? 0 : i + 1, k = i == 0 ? 2 : i - 1;
    const double side = p.face_side[f], di = d[i];
    if (side * di >= 0.0) continue;  // moving away from (or along) this face
    const double gap = side - o[i], abs_di = std::abs(di);
    if (std::abs(o[j] * di + gap * d[j]) <= abs_di && std::abs(o[k] * di + gap * d[k]) <= abs_di)
      return gap / di;
  }
  return kInf;
}

// Entry of o + t d into the sphere of radius r around c, for o outside it, or kInf; given
// b = (o - c) . d, oc2 = |o - c|^2 and dd = |d|^2.
inline double hit_cap(double b, double oc2, double r, double dd) {
  if (b >= 0.0) return kInf;
  const double c = oc2 - r * r;
  const double disc = b * b - dd * c;
  if (disc < 0.0) return kInf;
  return c / (std::sqrt(disc) - b);
}

// Entry into the round cone (convex hull of two spheres), origin outside: the nearest positive
// hit over both spheres and the slanted wall between the tangent circles.
inline double hit_round_cone(const Prepared& p, const Vector3d& d) {
  const double m2 = p.ba.dot(d), m3 = p.o.dot(d), dd = d.squaredNorm();
  double best = std::min(hit_cap(m3, p.m5, p.ra, dd), hit_cap(m3 - m2, p.m7, p.rb, dd));
  const double k2 = p.d2 * dd - m2 * m2;
  const double k1 = p.d2 * m3 - p.m1 * m2 + m2 * p.rr * p.ra;
  const double h = k1 * k1 - p.k0 * k2;
  if (h >= 0.0) {
    const double q = -(k1 + std::copysign(std::sqrt(h), k1));  // roots q / k2, k0 / q, stably
    const double roots[2] = {k2 != 0.0 ? q / k2 : kInf, q != 0.0 ? p.k0 / q : kInf};
    for (const double t : roots) {
      if (!(t > 0.0 && t < best)) continue;
      const double y = p.m1 - p.ra * p.rr + t * m2;  // axial position of the hit on the wall
      if (y > 0.0 && y < p.d2) best = t;
    }
  }
  return best;
}

// Nearest positive hit of a bounded solid of shape S (origin outside it), or kInf; a template so
// that the renderer's per-pixel loops are specialised per shape.
template <Shape S>
inline double hit(const Prepared& p, const Vector3d& d) {
  if constexpr (S == Shape::ellipsoid) return hit_sphere(p.o, d);
  if constexpr (S == Shape::box) return hit_cube(p, d);
  if constexpr (S == Shape::capsule) return hit_round_cone(p, d);
  return kInf;
}

// Outward normal (not unit) in W at the ray-space point x on the surface.
inline Vector3d normal_at(const Prepared& p, const Vector3d& x) {
  switch (p.shape) {
    case Shape::ellipsoid:
      return p.to_local.transpose() * x;
    case Shape::box: {
      int axis = 0;
      x.cwiseAbs().maxCoeff(&axis);
      return p.face_normal[axis][x[axis] < 0.0 ? 0 : 1];
    }
    case Shape::capsule: {
      const double y = p.ba.dot(x) - p.ra * p.rr;
      if (y <= 0.0) return x;
      if (y >= p.d2) return x - p.ba;
      return p.d2 * x - p.ba * y;
    }
    case Shape::plane:
      break;
  }
  return p.n;
}

// Texture coordinates of the ray-space surface point x.
inline TexPoint tex_point(const Prepared& p, const Vector3d& x) {
  TexPoint tp;
  if (p.shape == Shape::ellipsoid || p.shape == Shape::box) {
    tp.unit = x;
    tp.metric = x.cwiseProduct(p.extent_m);
  } else {
    tp.metric = p.tex_axes * x;
    tp.unit = tp.metric;
  }
  return tp;
}

// Tight bounds of a solid in the frame F, given T_F_W.
Eigen::AlignedBox3d bounds_in(const Primitive& s, const Eigen::Isometry3d& frame_from_world) {
  const Matrix3d& r = frame_from_world.linear();
  switch (s.shape) {
    case Shape::ellipsoid:
    case Shape::box: {
      const Matrix3d m = r * s.axes;
      const Vector3d half = s.shape == Shape::ellipsoid ? Vector3d(m.rowwise().norm())
                                                        : Vector3d(m.cwiseAbs().rowwise().sum());
      const Vector3d c = frame_from_world * s.p0;
      return {c - half, c + half};
    }
    case Shape::capsule: {
      const Vector3d c0 = frame_from_world * s.p0, c1 = frame_from_world * s.p1;
      const Vector3d r0 = Vector3d::Constant(std::max(s.r0, 0.0));
      const Vector3d r1 = Vector3d::Constant(std::max(s.r1, 0.0));
      return {(c0 - r0).cwiseMin(c1 - r1), (c0 + r0).cwiseMax(c1 + r1)};
    }
    case Shape::plane:
      break;
  }
  return {Vector3d::Constant(-kInf), Vector3d::Constant(kInf)};
}

// --- Rasterisation -----------------------------------------------------------------------------

struct PixelRect {
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // inclusive
  bool empty() const { return u1 < u0 || v1 < v0; }
};

// Range of x / z over x in [lo, hi], z in (z_near, z_far], z_far > 0: slopes of the pixel rays that
// can meet the box (unbounded when the box reaches the camera plane z = 0).
void slope_range(double lo, double hi, double z_near, double z_far, double& s_lo, double& s_hi) {
  s_lo = lo >= 0.0 ? lo / z_far : (z_near > 0.0 ? lo / z_near : -kInf);
  s_hi = hi <= 0.0 ? hi / z_far : (z_near > 0.0 ? hi / z_near : kInf);
}

// Pixels whose rays can meet the C-frame box `b` within max_depth (conservative by up to a pixel).
PixelRect screen_rect(const Eigen::AlignedBox3d& b, const PinholeCamera& cam, double max_depth) {
  PixelRect r;
  if (b.max().z() <= 0.0 || b.min().z() >= max_depth) return r;
  const double z_near = std::max(b.min().z(), 0.0), z_far = b.max().z();
  double sx_lo = 0, sx_hi = 0, sy_lo = 0, sy_hi = 0;
  slope_range(b.min().x(), b.max().x(), z_near, z_far, sx_lo, sx_hi);
  slope_range(b.min().y(), b.max().y(), z_near, z_far, sy_lo, sy_hi);
  // Clamp in double before converting: slopes may be huge or infinite.
  auto pixel = [](double x, int size) {
    return static_cast<int>(std::clamp(x, -1.0, static_cast<double>(size)));
  };
  r.u0 = std::max(0, pixel(std::floor(cam.fx * sx_lo + cam.cx), cam.width));
  r.u1 = std::min(cam.width - 1, pixel(std::ceil(cam.fx * sx_hi + cam.cx), cam.width));
  r.v0 = std::max(0, pixel(std::floor(cam.fy * sy_lo + cam.cy), cam.height));
  r.v1 = std::min(cam.height - 1, pixel(std::ceil(cam.fy * sy_hi + cam.cy), cam.height));
  return r;
}

// The pixel rays of one camera: pixel (u, v) looks along (slope_u[u], slope_v[v], 1) in C, so the
// ray parameter is the depth; inv_norm holds 1 / |ray| per pixel (row-major) for cos_incidence.
struct RayTable {
  PinholeCamera cam;
  std::vector<double> slope_u, slope_v;
  std::vector<float> inv_norm;
};

std::shared_ptr<const RayTable> make_ray_table(const PinholeCamera& cam) {
  auto t = std::make_shared<RayTable>();
  t->cam = cam;
  t->slope_u.resize(cam.width);
  t->slope_v.resize(cam.height);
  for (int u = 0; u < cam.width; ++u) t->slope_u[u] = (u - cam.cx) / cam.fx;
  for (int v = 0; v < cam.height; ++v) t->slope_v[v] = (v - cam.cy) / cam.fy;
  t->inv_norm.resize(std::size_t(cam.width) * cam.height);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double a = t->slope_u[u], b = t->slope_v[v];
      t->inv_norm[std::size_t(v) * cam.width + u] =
          static_cast<float>(1.0 / std::sqrt(a * a + b * b + 1.0));
    }
  return t;
}

// One draw's working state. The image is drawn band by band of rows [v0, v1), so the per-pixel
// scratch stays small and the z-buffer is still in cache when the band is shaded.
struct Target {
  RenderedFrame& frame;
  const RayTable& rays;
  bool fresh;  // the frame's buffers hold nothing yet: write every pixel
  int v0 = 0, v1 = 0;
  std::vector<std::int32_t> winner;  // per band pixel: the prepared solid seen; -1 = none drawn now
  std::int32_t* winner_row(int v) { return winner.data() + std::size_t(v - v0) * rays.cam.width; }
};

constexpr int kBandRows = 32;

// 1/t of plane `k` (-1: the far limit) along a row, affine in the pixel's slope s = (u - cx) / fx.
struct Line {
  double slope, offset;
  std::int32_t k;
  double at(double s) const { return slope * s + offset; }
};

class RayRenderer final : public Renderer {
 public:
  explicit RayRenderer(const RenderParams& params)
      : params_(params), light_w_(params.light_dir_w.normalized()) {}

  void render_into(const Solids& solids, const PinholeCamera& cam,
                   const Eigen::Isometry3d& world_from_camera, RenderedFrame& out) const override {
    cam.validate();
    out.depth_m.create(cam.height, cam.width, CV_32FC1);
    out.ir_albedo.create(cam.height, cam.width, CV_32FC1);
    out.cos_incidence.create(cam.height, cam.width, CV_32FC1);
    out.owner.create(cam.height, cam.width, CV_16UC1);
    if (params_.colour)
      out.colour.create(cam.height, cam.width, CV_8UC3);
    else
      out.colour.release();
    draw(out, true, solids, cam, world_from_camera);
  }

  void render_over_into(const RenderedFrame& background, const Solids& solids,
                        const PinholeCamera& cam, const Eigen::Isometry3d& world_from_camera,
                        RenderedFrame& out) const override {
    cam.validate();
    const cv::Size size(cam.width, cam.height);
    auto fits = [&](const cv::Mat& m, int type) { return m.size() == size && m.type() == type; };
    if (!fits(background.depth_m, CV_32FC1) || !fits(background.ir_albedo, CV_32FC1) ||
        !fits(background.cos_incidence, CV_32FC1) || !fits(background.owner, CV_16UC1))
      throw BadInput("", fmt::format("render_over: the background is not a {}x{} rendered frame",
                                     cam.width, cam.height));
    if (params_.colour != !background.colour.empty() ||
        (params_.colour && !fits(background.colour, CV_8UC3)))
      throw BadInput("", params_.colour
                             ? "render_over: the background has no colour image"
                             : "render_over: the background has colour, the renderer does not");
    if (&out != &background) {
      background.depth_m.copyTo(out.depth_m);
      background.ir_albedo.copyTo(out.ir_albedo);
      background.cos_incidence.copyTo(out.cos_incidence);
      background.owner.copyTo(out.owner);
      background.colour.copyTo(out.colour);
    }
    draw(out, false, solids, cam, world_from_camera);
  }

  const RenderParams& params() const override { return params_; }

 private:
  void draw(RenderedFrame& frame, bool fresh, const Solids& solids, const PinholeCamera& cam,
            const Eigen::Isometry3d& world_from_camera) const {
    const Vector3d eye_w = world_from_camera.translation();
    const Matrix3d& rot = world_from_camera.linear();
    std::vector<Prepared> prepared;
    prepared.reserve(solids.size());
    std::vector<std::int32_t> planes;
    for (std::size_t i = 0; i < solids.size(); ++i) {
      Prepared p = prepare_shape(solids[i], i);
      set_ray_origin(p, eye_w);
      if (p.contains_origin) continue;
      if (p.shape == Shape::plane) planes.push_back(static_cast<std::int32_t>(prepared.size()));
      prepared.push_back(p);
    }
    // 1/t of plane i is plane_inv_t[i] . (slope_u, slope_v, 1).
    std::vector<Vector3d> plane_inv_t;
    for (const std::int32_t k : planes)
      plane_inv_t.push_back(rot.transpose() * prepared[k].n / prepared[k].num);
    // Bounded solids front to back, so that hidden pixels are rejected before their ray test.
    struct Job {
      std::int32_t k;
      float z_min;  // no hit of the solid is nearer than this depth
      PixelRect rect;
    };
    std::vector<Job> jobs;
    const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
    for (std::size_t k = 0; k < prepared.size(); ++k) {
      if (prepared[k].shape == Shape::plane) continue;
      const Eigen::AlignedBox3d box = bounds_in(*prepared[k].solid, camera_from_world);
      const PixelRect rect = screen_rect(box, cam, params_.max_depth_m);
      if (!rect.empty())
        jobs.push_back(
            {static_cast<std::int32_t>(k), static_cast<float>(std::max(box.min().z(), 0.0)), rect});
    }
    std::stable_sort(jobs.begin(), jobs.end(),
                     [](const Job& a, const Job& b) { return a.z_min < b.z_min; });

    const std::shared_ptr<const RayTable> rays = ray_table(cam);
    Target tg{frame, *rays, fresh, 0, 0, {}};
    tg.winner.resize(std::size_t(kBandRows) * cam.width);
    for (tg.v0 = 0; tg.v0 < cam.height; tg.v0 = tg.v1) {
      tg.v1 = std::min(cam.height, tg.v0 + kBandRows);
      std::fill(tg.winner.begin(), tg.winner.end(), -1);
      if (!planes.empty())
        draw_planes(tg, planes, plane_inv_t);
      else if (fresh)
        frame.depth_m.rowRange(tg.v0, tg.v1).setTo(0.0f);
      for (const Job& job : jobs) {
        PixelRect rect = job.rect;
        rect.v0 = std::max(rect.v0, tg.v0);
        rect.v1 = std::min(rect.v1, tg.v1 - 1);
        if (rect.empty()) continue;
        const Prepared& p = prepared[job.k];
        switch (p.shape) {
          case Shape::ellipsoid:
            draw_bounded<Shape::ellipsoid>(tg, p, job.k, job.z_min, rect, rot);
            break;
          case Shape::box:
            draw_bounded<Shape::box>(tg, p, job.k, job.z_min, rect, rot);
            break;
          case Shape::capsule:
            draw_bounded<Shape::capsule>(tg, p, job.k, job.z_min, rect, rot);
            break;
          case Shape::plane:
            break;
        }
      }
      shade(tg, prepared, rot);
    }
  }

  // Planes row by row. A plane's 1/t is affine in the pixel slope, so along a row the nearest
  // plane is the upper envelope of a few lines (one more line stands for max_depth_m): the
  // winners come in runs found from the lines' crossings, and each pixel costs one division.
  void draw_planes(Target& tg, const std::vector<std::int32_t>& planes,
                   const std::vector<Vector3d>& inv_t) const {
    const PinholeCamera& cam = tg.rays.cam;
    const std::vector<double>& s = tg.rays.slope_u;
    std::vector<Line> lines(planes.size() + 1);
    lines[0] = {0.0, 1.0 / params_.max_depth_m, -1};
    for (int v = tg.v0; v < tg.v1; ++v) {
      for (std::size_t i = 0; i < planes.size(); ++i)
        lines[i + 1] = {inv_t[i].x(), inv_t[i].y() * tg.rays.slope_v[v] + inv_t[i].z(), planes[i]};
      for (int u = 0; u < cam.width;) {
        // The line on top at u (the far limit, then list order, win ties)...
        std::size_t top = 0;
        for (std::size_t i = 1; i < lines.size(); ++i)
          if (lines[i].at(s[u]) > lines[top].at(s[u])) top = i;
        // ...stays on top until a steeper line overtakes it.
        const Line& l = lines[top];
        int end = cam.width;
        for (const Line& m : lines) {
          if (m.slope <= l.slope) continue;
          const double cross = (l.offset - m.offset) / (m.slope - l.slope);
          int c = static_cast<int>(
              std::clamp(std::floor(cross * cam.fx + cam.cx) + 1.0, u + 1.0, double(end)));
          // Settle rounding in the crossing by evaluating the two lines themselves.
          while (c > u + 1 && m.at(s[c - 1]) > l.at(s[c - 1])) --c;
          while (c < end && !(m.at(s[c]) > l.at(s[c]))) ++c;
          end = c;
        }
        fill_plane_run(tg, v, u, end, l);
        u = end;
      }
    }
  }

  void fill_plane_run(Target& tg, int v, int u_begin, int u_end, const Line& l) const {
    float* depth = tg.frame.depth_m.ptr<float>(v);
    std::int32_t* winner = tg.winner_row(v);
    if (l.k < 0) {
      if (tg.fresh) std::fill(depth + u_begin, depth + u_end, 0.0f);
      return;
    }
    const std::vector<double>& s = tg.rays.slope_u;
    if (tg.fresh) {
      for (int u = u_begin; u < u_end; ++u) depth[u] = static_cast<float>(1.0 / l.at(s[u]));
      std::fill(winner + u_begin, winner + u_end, l.k);
      return;
    }
    for (int u = u_begin; u < u_end; ++u) {
      const auto zt = static_cast<float>(1.0 / l.at(s[u]));
      if (depth[u] == 0.0f || zt < depth[u]) {  // the background wins ties
        depth[u] = zt;
        winner[u] = l.k;
      }
    }
  }

  // Z-buffer test of one bounded solid over its screen rectangle. A pixel shows the nearest
  // surface (depth rounded to float), on ties the earliest in the list, whatever the draw order;
  // the background of render_over counts as earlier than every solid.
  template <Shape S>
  void draw_bounded(Target& tg, const Prepared& p, std::int32_t k, float z_min,
                    const PixelRect& rect, const Matrix3d& rot) const {
    // The pixel ray (a, b, 1) in C is a * ex + b * ey + ez in the solid's ray space.
    const Matrix3d m = p.to_local * rot;
    const Vector3d ex = m.col(0), ey = m.col(1), ez = m.col(2);
    const double far = params_.max_depth_m;
    for (int v = rect.v0; v <= rect.v1; ++v) {
      const Vector3d row = tg.rays.slope_v[v] * ey + ez;
      float* depth = tg.frame.depth_m.ptr<float>(v);
      std::int32_t* winner = tg.winner_row(v);
      for (int u = rect.u0; u <= rect.u1; ++u) {
        const float z = depth[u];
        if (z != 0.0f && z < z_min) continue;  // hidden behind what is there
        const double t = hit<S>(p, tg.rays.slope_u[u] * ex + row);
        if (!(t < far)) continue;
        const auto zt = static_cast<float>(t);
        if (z == 0.0f || zt < z || (zt == z && k < winner[u])) {
          depth[u] = zt;
          winner[u] = k;
        }
      }
    }
  }

  // Fills albedo, incidence, owner and colour run by run of pixels with the same winner.
  void shade(Target& tg, const std::vector<Prepared>& prepared, const Matrix3d& rot) const {
    const int width = tg.rays.cam.width;
    for (int v = tg.v0; v < tg.v1; ++v) {
      const std::int32_t* winner = tg.winner_row(v);
      for (int u = 0; u < width;) {
        const std::int32_t k = winner[u];
        int end = u + 1;
        while (end < width && winner[end] == k) ++end;
        if (k >= 0)
          shade_run(tg, prepared[k], rot, v, u, end);
        else if (tg.fresh)
          clear_run(tg.frame, v, u, end);
        u = end;
      }
    }
  }

  void clear_run(RenderedFrame& f, int v, int u_begin, int u_end) const {
    std::fill(f.ir_albedo.ptr<float>(v) + u_begin, f.ir_albedo.ptr<float>(v) + u_end, 0.0f);
    std::fill(f.cos_incidence.ptr<float>(v) + u_begin, f.cos_incidence.ptr<float>(v) + u_end, 0.0f);
    std::fill(f.owner.ptr<std::uint16_t>(v) + u_begin, f.owner.ptr<std::uint16_t>(v) + u_end,
              std::uint16_t{0});
    if (!f.colour.empty())
      std::fill(f.colour.ptr<cv::Vec3b>(v) + u_begin, f.colour.ptr<cv::Vec3b>(v) + u_end,
                params_.background_bgr);
  }

  void shade_run(Target& tg, const Prepared& p, const Matrix3d& rot, int v, int u_begin,
                 int u_end) const {
    RenderedFrame& f = tg.frame;
    const RayTable& rays = tg.rays;
    const float* inv_norm = rays.inv_norm.data() + std::size_t(v) * rays.cam.width;
    const double sv = rays.slope_v[v];
    const float* depth = f.depth_m.ptr<float>(v);
    float* cosine = f.cos_incidence.ptr<float>(v);
    const Material& mat = p.solid->material;
    std::fill(f.ir_albedo.ptr<float>(v) + u_begin, f.ir_albedo.ptr<float>(v) + u_end,
              mat.ir_albedo);
    std::fill(f.owner.ptr<std::uint16_t>(v) + u_begin, f.owner.ptr<std::uint16_t>(v) + u_end,
              static_cast<std::uint16_t>(std::clamp(p.solid->owner, 0, 65535)));
    cv::Vec3b* colour = params_.colour ? f.colour.ptr<cv::Vec3b>(v) : nullptr;
    const double fx = rays.cam.fx;

    // The pixel ray (a, b, 1) in C, in ray space (for the hit point) and in W (for lighting).
    const Matrix3d m = p.to_local * rot;
    const Vector3d ex = m.col(0), row = sv * m.col(1) + m.col(2);
    const Vector3d rx_w = rot.col(0), row_w = sv * rot.col(1) + rot.col(2);
    if (p.shape == Shape::plane) {
      // cos = |n . ray| / |ray| with n . ray affine along the row.
      const Vector3d n_c = rot.transpose() * p.n;
      const double na = n_c.x(), nb = n_c.y() * sv + n_c.z();
      for (int u = u_begin; u < u_end; ++u)
        cosine[u] = static_cast<float>(std::abs(na * rays.slope_u[u] + nb)) * inv_norm[u];
      if (colour) {
        const Vector3d n_w = p.num > 0.0 ? Vector3d(-p.n) : p.n;  // the side the camera sees
        for (int u = u_begin; u < u_end; ++u) {
          const double a = rays.slope_u[u];
          const Vector3d x = p.o + double(depth[u]) * (a * ex + row);
          colour[u] = lit(mat, tex_point(p, x), n_w, cosine[u], depth[u] / (inv_norm[u] * fx));
        }
      }
      return;
    }
    for (int u = u_begin; u < u_end; ++u) {
      const double a = rays.slope_u[u];
      const Vector3d x = p.o + double(depth[u]) * (a * ex + row);
      Vector3d n_w = normal_at(p, x).normalized();
      const double nd = n_w.dot(a * rx_w + row_w) * inv_norm[u];
      cosine[u] = static_cast<float>(std::abs(nd));
      if (colour) {
        if (nd > 0.0) n_w = -n_w;
        colour[u] = lit(mat, tex_point(p, x), n_w, cosine[u], depth[u] / (inv_norm[u] * fx));
      }
    }
  }

  // The shaded colour of a surface point with viewer-side unit normal n_w, seen at incidence
  // cosine `cos_in`; pixel_m is the pixel's width at the point's distance.
  cv::Vec3b lit(const Material& mat, TexPoint tp, const Vector3d& n_w, double cos_in,
                double pixel_m) const {
    tp.footprint_m = pixel_m / std::max(cos_in, 0.1);
    const double light = params_.ambient + params_.key_light * std::max(0.0, n_w.dot(light_w_)) +
                         params_.camera_light * cos_in;
    const cv::Vec3f base = texture_bgr(mat, tp) * static_cast<float>(light);
    return {cv::saturate_cast<std::uint8_t>(base[0]), cv::saturate_cast<std::uint8_t>(base[1]),
            cv::saturate_cast<std::uint8_t>(base[2])};
  }

  // The ray table of `cam`, built on first use; the few most recent cameras are kept.
  std::shared_ptr<const RayTable> ray_table(const PinholeCamera& cam) const {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it =
        std::find_if(cache_.begin(), cache_.end(), [&](const auto& t) { return t->cam == cam; });
    if (it == cache_.end()) {
      if (cache_.size() == kCachedCameras) cache_.pop_back();
      cache_.insert(cache_.begin(), make_ray_table(cam));
    } else {
      std::rotate(cache_.begin(), it, it + 1);
    }
    return cache_.front();
  }

  static constexpr std::size_t kCachedCameras = 4;
  RenderParams params_;
  Vector3d light_w_;
  mutable std::mutex cache_mutex_;
  mutable std::vector<std::shared_ptr<const RayTable>> cache_;  // most recently used first
};

}  // namespace

void RenderParams::validate() const {
  require(light_dir_w.allFinite() && light_dir_w.norm() > 0.0, "light_dir_w",
          "must be a finite non-zero vector");
  require(std::isfinite(key_light) && key_light >= 0.0, "key_light", "must be >= 0");
  require(std::isfinite(camera_light) && camera_light >= 0.0, "camera_light", "must be >= 0");
  require(std::isfinite(ambient) && ambient >= 0.0, "ambient", "must be >= 0");
  require(std::isfinite(max_depth_m) && max_depth_m > 0.0, "max_depth_m", "must be > 0");
}

std::unique_ptr<Renderer> Renderer::create(const RenderParams& params) {
  params.validate();
  return std::make_unique<RayRenderer>(params);
}

RenderedFrame Renderer::render(const Solids& solids, const PinholeCamera& cam,
                               const Eigen::Isometry3d& world_from_camera) const {
  RenderedFrame f;
  render_into(solids, cam, world_from_camera, f);
  return f;
}

RenderedFrame Renderer::render_over(const RenderedFrame& background, const Solids& solids,
                                    const PinholeCamera& cam,
                                    const Eigen::Isometry3d& world_from_camera) const {
  RenderedFrame f;
  render_over_into(background, solids, cam, world_from_camera, f);
  return f;
}

std::optional<RayHit> intersect(const Primitive& solid, const Vector3d& origin_w,
                                const Vector3d& dir_w) {
  if (!dir_w.allFinite() || dir_w.squaredNorm() == 0.0)
    throw std::invalid_argument("intersect: the ray direction must be finite and non-zero");
  Prepared p = prepare_shape(solid, 0);
  set_ray_origin(p, origin_w);
  if (p.contains_origin) return std::nullopt;
  // The ray in ray space: scaled for ellipsoids and boxes, as is for capsules and planes.
  const Vector3d d =
      p.shape == Shape::ellipsoid || p.shape == Shape::box ? Vector3d(p.to_local * dir_w) : dir_w;
  double t = kInf;
  switch (p.shape) {
    case Shape::ellipsoid:
      t = hit<Shape::ellipsoid>(p, d);
      break;
    case Shape::box:
      t = hit<Shape::box>(p, d);
      break;
    case Shape::capsule:
      t = hit<Shape::capsule>(p, d);
      break;
    case Shape::plane: {
      const double nd = p.n.dot(d);
      if (nd != 0.0 && p.num / nd > 0.0) t = p.num / nd;
      break;
    }
  }
  if (!std::isfinite(t)) return std::nullopt;
  return RayHit{t, normal_at(p, p.o + t * d).normalized()};
}

Eigen::AlignedBox3d bounds(const Primitive& solid) {
  return bounds_in(solid, Eigen::Isometry3d::Identity());
}

}  // namespace orient::sim
