#pragma once
// The simulator's renderer: exact ray casting of Solids through a pinhole camera, producing the
// per-pixel RenderedFrame (true depth, near-infrared albedo, incidence, owner, optional colour).

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core/matx.hpp>
#include <optional>

#include "orient/camera.hpp"
#include "orient/sim/primitives.hpp"
#include "orient/sim/rendered_frame.hpp"

namespace orient::sim {

/// How the renderer shades colour and which depths it draws. Defaults suit an indoor room lit from
/// the ceiling with some light from the camera's side (a face turned to the camera is front-lit).
struct RenderParams {
  bool colour = false;  ///< also fill RenderedFrame::colour (CV_8UC3 BGR); about 3x the time
  /// Direction from a surface towards the key light, in W (z up); normalised by the renderer.
  Eigen::Vector3d light_dir_w{0.0, 0.0, 1.0};
  double key_light = 0.45;    ///< Lambert share of the key light, >= 0
  double camera_light = 0.3;  ///< Lambert share of a fill light at the camera, >= 0
  double ambient = 0.35;      ///< share of a surface's colour seen without any direct light, >= 0
  double max_depth_m = 50.0;  ///< surfaces farther than this (along the optical axis) are not drawn
  cv::Vec3b background_bgr{0, 0, 0};  ///< colour of pixels whose ray hits nothing
  /// Throws InvalidParams naming the field (negative light shares, zero light direction,
  /// non-positive max_depth_m, non-finite values).
  void validate() const;
};

/// Ray casts solids into a RenderedFrame.
///
/// A pixel's ray starts at the optical centre; depth_m is the hit's z in C (not the ray length).
/// Every surface in front of the camera (z > 0) up to max_depth_m is drawn; a solid that contains
/// the optical centre is not drawn. Intersections are exact for every Shape; each bounded solid is
/// tested only inside a conservative screen rectangle of its bounds, with a z-buffer; where two
/// surfaces round to the same float depth the earlier solid in the list wins.
///
/// Textures (Texture::face, hair, fabric, wood) change the colour image only; ir_albedo is the
/// material's. The face texture is drawn on the forward side (axes.col(1)) of an ellipsoid whose
/// axes.col(2) points up; it is made for OpenCV's Haar frontal-face cascades at 1-2.5 m.
///
/// The result is a deterministic function of the inputs. The only state is a cache of the pixel
/// rays of the last few cameras, guarded by a mutex: one Renderer may serve several threads.
class Renderer {
 public:
  using Params = RenderParams;
  /// Validates `params` (throws InvalidParams) and returns the renderer.
  static std::unique_ptr<Renderer> create(const RenderParams& params = {});
  virtual ~Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders `solids` (in W) seen by `cam` posed at `world_from_camera` (T_W_C: maps a point in
  /// C, x right, y down, z forward, to W). Throws InvalidParams for bad intrinsics and
  /// std::invalid_argument for a degenerate solid (zero or dependent axes, bad radii, zero plane
  /// normal, non-finite values).
  RenderedFrame render(const Solids& solids, const PinholeCamera& cam,
                       const Eigen::Isometry3d& world_from_camera) const;

  /// Composites `solids` over `background`, a frame this renderer rendered with the same camera
  /// and pose (a static room), so that only the pixels the solids cover cost ray tests. The result
  /// equals render(background's solids followed by `solids`) except where depths tie exactly.
  /// Throws BadInput if the background's buffers do not fit `cam` and params().colour.
  RenderedFrame render_over(const RenderedFrame& background, const Solids& solids,
                            const PinholeCamera& cam,
                            const Eigen::Isometry3d& world_from_camera) const;

  /// As render(), writing into `out` and reusing its buffers when their size and type fit (then
  /// nothing is allocated). Any Mat sharing memory with `out`'s buffers sees the new frame.
  virtual void render_into(const Solids& solids, const PinholeCamera& cam,
                           const Eigen::Isometry3d& world_from_camera,
                           RenderedFrame& out) const = 0;

  /// As render_over(), writing into `out` (reused as in render_into). `out` may be `background`
  /// itself, which then composites in place.
  virtual void render_over_into(const RenderedFrame& background, const Solids& solids,
                                const PinholeCamera& cam,
                                const Eigen::Isometry3d& world_from_camera,
                                RenderedFrame& out) const = 0;

  virtual const RenderParams& params() const = 0;

 protected:
  Renderer() = default;
};

/// The first point where a ray meets a solid.
struct RayHit {
  double t = 0.0;            ///< the hit is origin + t * dir (t in units of |dir|)
  Eigen::Vector3d normal_w;  ///< unit outward surface normal at the hit (for a plane: axes.col(2))
};

/// Exact intersection of the ray origin + t * dir, t > 0, with `solid` (the renderer's own kernel).
/// Returns the entry point, or nothing when the ray misses, the hit is behind the origin, or the
/// origin is inside the solid. Planes are hit from either side. Throws std::invalid_argument for a
/// degenerate solid or a zero `dir`.
std::optional<RayHit> intersect(const Primitive& solid, const Eigen::Vector3d& origin_w,
                                const Eigen::Vector3d& dir_w);

/// Axis-aligned bounds of a solid in W, tight for every shape; all-infinite for a plane.
Eigen::AlignedBox3d bounds(const Primitive& solid);

}  // namespace orient::sim
