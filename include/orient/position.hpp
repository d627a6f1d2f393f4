#pragma once
// A person's world position from their upper-body box and the depth inside it (000 section
// 4.4.1, Table 7): the centre of the torso's volume, [x, y, z] in the camera's ground frame G
// (docs/formats.md), metres.
//
// The visible surface is not the position: the box's torso region holds the person's front
// surface, holes and background. The person's nearest surface is a low quantile of the region's
// valid depths (robust to holes, to stray near pixels and to background, whatever its share).
// From there the body's axis lies, away from the camera, one half body depth further, where
// the body's cross-section is an ellipse (shoulders and arms across, chest to back) seen from
// an angle the box's width tells: facing the camera ~0.1 m, side-on ~0.25 m.

#include <Eigen/Core>
#include <optional>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"

namespace orient {

struct PositionParams {
  /// The torso region of an upper-body box (head top to hips), as fractions of the box's width
  /// (left, right) and height (top, bottom) from its top-left corner: below the shoulders,
  /// inside the upper arms.
  double torso_left_rel = 0.25;
  double torso_right_rel = 0.75;
  double torso_top_rel = 0.4;
  double torso_bottom_rel = 0.85;
  /// Row of the torso's volume centre, as a fraction of the box height from its top. For an
  /// adult the box spans ~1.75 m (head top) to ~0.9 m (hips) and the torso centre is at ~1.18 m.
  double torso_centre_rel = 0.67;
  /// The person's nearest surface is this quantile of the region's valid depths (0 = the
  /// nearest pixel; 0.05 ignores a few stray near pixels).
  double front_quantile = 0.05;
  /// Depths beyond the front + this margin are background (a wall, another person); fewer than
  /// min_valid_pixels depths within it: no depth, metres.
  double background_margin_m = 0.4;
  /// The body's cross-section at the torso, an ellipse: half its width across the shoulders and
  /// upper arms, half its depth from chest to back, metres. Seen at yaw theta, its visible half
  /// width W and its half depth along the ray D obey W^2 + D^2 = a^2 + b^2, so the box's width
  /// gives D = sqrt(a^2 + b^2 - W^2), clamped to [b, a]: b facing the camera (or back to it), a
  /// side-on. A box at the image's left or right border has no trustworthy width: D = b.
  double body_half_width_m = 0.27;
  double body_half_depth_m = 0.135;
  int min_valid_pixels = 10;

  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// The person's nearest torso surface, as a depth along the optical axis: where the torso
/// centre pixel's ray (see torso_centre_g) is as far from the camera, horizontally in G, as the
/// front_quantile of the torso region's valid pixels. (For a level camera, simply that quantile
/// of their depths; a pitched camera's depth shrinks up a vertical body, the floor distance does
/// not.) Empty when the region (clipped to the image) holds fewer than min_valid_pixels valid
/// depths within background_margin_m of the front. Throws BadInput for an invalid frame,
/// InvalidParams for invalid params or camera.
std::optional<double> torso_surface_depth_m(const DepthFrame& frame, const Camera& camera,
                                            const Box& box, const PositionParams& params = {});

/// The torso centre in G of a person whose box is `box` and whose nearest torso surface is at
/// `surface_depth_m` (> 0) along the optical axis: the torso centre pixel (box centre column,
/// row torso_centre_rel) back-projected at that depth, then the body's half depth D (see
/// PositionParams) further away from the camera, horizontally (the body's axis is vertical). Throws
/// InvalidParams for a non-positive depth or invalid params or camera.
Eigen::Vector3d torso_centre_g(const Box& box, double surface_depth_m, const Camera& camera,
                               const PositionParams& params = {});

/// torso_centre_g at torso_surface_depth_m; empty when there is no valid depth in the box.
std::optional<Eigen::Vector3d> estimate_position(const DepthFrame& frame, const Camera& camera,
                                                 const Box& box, const PositionParams& params = {});

}  // namespace orient
