#pragma once
// The pinhole depth camera and the ground frame G (see docs/formats.md).
//   C: OpenCV optical frame, x right, y down, z along the optical axis.
//   G: origin on the floor below the optical centre, x right, y forward, z up.

#include <Eigen/Geometry>
#include <vector>

namespace orient {

/// Pinhole intrinsics of a rectified image. Pixel (u, v) is the centre of column u, row v.
struct PinholeCamera {
  int width = 640;    ///< pixels
  int height = 480;   ///< pixels
  double fx = 525.0;  ///< focal length, pixels
  double fy = 525.0;  ///< focal length, pixels
  double cx = 319.5;  ///< principal point, pixels
  double cy = 239.5;  ///< principal point, pixels

  /// Point in C of the pixel (u, v) at depth z (metres along the optical axis).
  Eigen::Vector3d back_project(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  /// Pixel of a point in C (z must be > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
  /// Throws InvalidParams naming the bad field (non-positive size or focal length, non-finite values).
  void validate() const;
  bool operator==(const PinholeCamera& o) const {
    return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx &&
           cy == o.cy;
  }
};

/// The ground frame G of a camera mounted height_m above a flat floor, pitched down by pitch_deg.
struct GroundFrame {
  double height_m = 1.2;   ///< optical centre above the floor, metres
  double pitch_deg = 0.0;  ///< positive = looking down

  /// T_G_C: p_G = ground_from_camera() * p_C.
  Eigen::Isometry3d ground_from_camera() const;
  Eigen::Vector3d to_ground(const Eigen::Vector3d& p_c) const { return ground_from_camera() * p_c; }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_g) const {
    return ground_from_camera().inverse() * p_g;
  }
  void validate() const;
};

/// Everything a dataset's camera.yaml says about its camera.
struct Camera {
  PinholeCamera pinhole;
  double depth_scale = 0.001;      ///< metres per depth unit
  GroundFrame ground;              ///< mounting height and pitch
  bool height_given = false;       ///< camera_height_m was present (else the 1.2 m default)
  double fps = 30.0;               ///< frame rate when frames.csv has no timestamps
  std::vector<double> distortion;  ///< as read; orient assumes rectified frames
  void validate() const;
  bool operator==(const Camera& o) const;
};

}  // namespace orient
