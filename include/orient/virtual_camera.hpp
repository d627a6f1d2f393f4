#pragma once
// The virtual camera of a box (002 sections 4.1-4.2, Eqs. 2-12) and the weak-perspective metric
// transform (002 section 4.4, Eqs. 13-14); docs/virtual-camera.md gives the derivations, the
// choices and the measured cost.
//
// A virtual camera C' shares the real camera's optical centre, is rotated so that its optical axis
// runs through the box's centre and has the focal length f' that fits the box into a fixed square
// crop. Its crop shows a person at the image border as if they stood on the optical axis:
// no perspective stretching, and a surface facing the ray through it is fronto-parallel in C'.
//
// Frames: C is the real camera's optical frame (x right, y down, z forward); C' the virtual one,
// with the same conventions. camera_from_virtual = C_CC' maps a point in C' to C.

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"

namespace orient {

/// How the virtual camera's rotation C_CC' is chosen; both put the box's centre on its axis.
enum class VirtualRotation {
  /// Pan about the vertical, then tilt about the new x axis: the virtual x axis stays horizontal
  /// (perpendicular to the `down` direction), so the crop is not rolled and the rows of the crop
  /// stay level, as the orientation features (horizontal profiles, HOG) expect.
  zero_roll,
  /// 002 Eqs. 3-4: the Rodrigues rotation about the axis perpendicular to the optical axis and
  /// the box centre's ray, by the angle between them (the smallest rotation). For a box off both
  /// image axes this rolls the crop: 6 degrees at a VGA Kinect's image corner, 1.8 halfway there.
  minimal,
};

/// Which points of the box f' keeps within the crop.
enum class VirtualFit {
  /// 002 Eq. 11: the four corners, so the whole box is in the crop. Off-axis, the box's image in
  /// C' is a keystone wider than the person, so an off-axis person comes out smaller than the
  /// same person on the axis (up to 10 % in linear size at 26.6 degrees bearing, 2.24 m;
  /// docs/virtual-camera.md).
  corners,
  /// The midpoints of the four edges: the box's extent through its centre (up to 7 % in the same
  /// cases, as a plain crop of the box); the corners may then lie slightly outside the crop.
  edge_midpoints,
};

struct VirtualCameraParams {
  /// Side of the square crop, pixels (d_img of 002 Eq. 2; 002 uses 224 for its network, 96 is
  /// the detector window's height: the depth features need no more). In [8, 4096].
  int crop_px = 96;
  /// The box's largest half-extent in the virtual image is crop_px / 2 / margin: 1 fits the box
  /// exactly (002 Eq. 11, the box touches the crop's edge along its longer side), > 1 adds context
  /// around it. In [1, 10].
  double margin = 1.0;
  VirtualRotation rotation = VirtualRotation::zero_roll;
  VirtualFit fit = VirtualFit::corners;
  /// Depth crops interpolate bilinearly only where the 4 source neighbours are all valid and
  /// within this range of each other, metres; elsewhere (holes, depth edges) the nearest source
  /// pixel is taken, so no value is an average with a hole or across an edge. 0 = always the
  /// nearest pixel. 0.05 m passes a surface seen at 70 degrees incidence at 5 m with a 525 px
  /// focal length (0.026 m per pixel) and stops at a body's silhouette. In [0, 1].
  double depth_blend_step_m = 0.05;
  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// The virtual camera C' of one box in one real camera C.
struct VirtualCamera {
  PinholeCamera source;      ///< the real camera K_C
  PinholeCamera intrinsics;  ///< K_C': crop_px square, fx = fy = f', c' = ((crop_px - 1) / 2)
  Eigen::Matrix3d camera_from_virtual = Eigen::Matrix3d::Identity();  ///< C_CC': p_C = C_CC' p_C'

  /// f', pixels.
  double focal_px() const { return intrinsics.fx; }
  /// d_img, pixels.
  int size_px() const { return intrinsics.width; }
  /// Eq. 12: H = K_C C_CC' K_C'^-1 maps a homogeneous crop pixel to a source pixel. The third
  /// component of H u' is the z in C of the crop pixel's ray (x', y', 1) in C'.
  Eigen::Matrix3d homography() const;
  /// The source pixel a crop pixel shows (Eq. 12). The crop pixel's ray must point in front of C.
  Eigen::Vector2d to_source(const Eigen::Vector2d& crop_px) const;
  /// The crop pixel showing a source pixel (H^-1). The source pixel's ray must point in front of
  /// C' (true for every pixel within 90 degrees of the virtual axis).
  Eigen::Vector2d to_crop(const Eigen::Vector2d& source_px) const;
  Eigen::Vector3d to_virtual(const Eigen::Vector3d& p_c) const {
    return camera_from_virtual.transpose() * p_c;
  }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_v) const { return camera_from_virtual * p_v; }
};

/// The virtual camera of `box` (pixels of `camera`; corners (x, y) and (x + w, y + h) in the
/// pixel-centre coordinates of PinholeCamera), Eqs. 2-11: C_CC' takes C's optical axis onto the
/// ray through the box's centre (Box::cx, cy); f' is the largest focal length that keeps the four
/// corners (or edge midpoints, params.fit) within the crop (with params.margin). `down_c` is the
/// downward vertical in C, used by VirtualRotation::zero_roll (C's own y axis for a camera without
/// roll). Throws InvalidParams for invalid params, intrinsics or a zero or non-finite down_c;
/// BadInput("box", reason) for an empty or non-finite box, a box whose centre ray is parallel to
/// down_c or whose corners do not all lie in front of C'.
VirtualCamera make_virtual_camera(const PinholeCamera& camera, const Box& box,
                                  const VirtualCameraParams& params = {},
                                  const Eigen::Vector3d& down_c = Eigen::Vector3d::UnitY());
/// As above, with the down direction of the camera's ground frame (its pitch): zero_roll then
/// keeps the virtual x axis parallel to the floor.
VirtualCamera make_virtual_camera(const Camera& camera, const Box& box,
                                  const VirtualCameraParams& params = {});

/// Eq. 12 on an image registered to the source camera (any type cv::remap takes, e.g. CV_8UC3):
/// a size_px() square crop, bilinear, 0 outside the source. Throws BadInput when the image is
/// empty or not of the source camera's size.
cv::Mat virtual_crop_image(const cv::Mat& image, const VirtualCamera& vc);

/// The depth crop, CV_32FC1 metres along C''s optical axis (0 = no reading or outside the
/// source): each crop pixel's source depth z_C (sampled as depth_blend_step_m says) is
/// re-expressed as the z in C' of the same 3D point, z_C' = z_C / (H u')_3. A plain pixel remap of
/// z_C would be wrong: an off-axis fronto-parallel plane must appear tilted by the bearing in C'.
/// Throws InvalidParams for invalid params, BadInput for an invalid frame (DepthFrame::validate)
/// or one not of the source camera's size.
cv::Mat virtual_crop_depth(const DepthFrame& frame, const VirtualCamera& vc,
                           const VirtualCameraParams& params = {});

/// The frame as the virtual camera sees it: depth as virtual_crop_depth (CV_32FC1), colour as
/// virtual_crop_image when the frame has colour, number and timestamp kept, and the pose
/// T_W_C' = T_W_C C_CC' when the frame has one. Throws as virtual_crop_depth.
DepthFrame virtual_crop(const DepthFrame& frame, const VirtualCamera& vc,
                        const VirtualCameraParams& params = {});

/// A weak-perspective camera as a body-mesh or 2D/3D pose regressor (HMR, SPIN) outputs it for
/// the virtual crop: a body point X (metres, in the body frame aligned with C') appears at the
/// normalised crop coordinates s (X_x + t_x, X_y + t_y), where (-1, -1) and (1, 1) are the crop's
/// outer corners (top-left, bottom-right) and (0, 0) its centre.
struct WeakPerspective {
  double scale = 1.0;                                     ///< s, normalised units per metre (> 0)
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();  ///< t, metres
};

/// Eq. 13: the body's distance along C''s axis t_z = 2 f' / (s d_img), metres. Throws
/// BadInput("weak perspective", reason) for a non-positive or non-finite scale.
double weak_perspective_depth_m(const VirtualCamera& vc, const WeakPerspective& wp);

/// Eq. 14: T_CB = T_CC' T_C'B, the metric pose of the body frame B in C, with T_C'B =
/// [C_C'B | (t_x, t_y, t_z)] and T_CC' = [C_CC' | 0]. `virtual_from_body` is C_C'B, the regressor's
/// axis convention (identity when its body axes are C''s). The body's root (X = 0) projects exactly
/// to s t in the crop. Throws as weak_perspective_depth_m, and BadInput("weak perspective", reason)
/// for a non-finite translation or a virtual_from_body that is not a rotation.
Eigen::Isometry3d camera_from_body(
    const VirtualCamera& vc, const WeakPerspective& wp,
    const Eigen::Matrix3d& virtual_from_body = Eigen::Matrix3d::Identity());

/// A keypoint at normalised crop coordinates (as WeakPerspective's) whose depth along C''s axis is
/// depth_m (measured in the depth crop, or t_z of Eq. 13 for the body's root): the metric point
/// in C. Throws BadInput("keypoint", reason) for a non-positive or non-finite depth or
/// non-finite coordinates.
Eigen::Vector3d crop_point_to_camera(const VirtualCamera& vc, const Eigen::Vector2d& normalised,
                                     double depth_m);

}  // namespace orient
