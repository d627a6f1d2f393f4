#include "orient/camera.hpp"

#include <cmath>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {
void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string(field) + " " + why);
}
}  // namespace

void PinholeCamera::validate() const {
  require(width > 0 && height > 0, "image_width/image_height", "must be positive");
  require(std::isfinite(fx) && fx > 0.0, "fx", "(focal length) must be a positive number");
  require(std::isfinite(fy) && fy > 0.0, "fy", "(focal length) must be a positive number");
  require(std::isfinite(cx) && std::isfinite(cy), "cx/cy", "must be finite");
}

Eigen::Isometry3d GroundFrame::ground_from_camera() const {
  const double s = std::sin(deg2rad(pitch_deg)), c = std::cos(deg2rad(pitch_deg));
  Eigen::Matrix3d r;
  // Columns: the camera's x (right), y (down) and z (optical axis) axes expressed in G.
  r << 1, 0, 0,  //
      0, -s, c,  //
      0, -c, -s;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(0, 0, height_m);
  return t;
}

void GroundFrame::validate() const {
  require(std::isfinite(height_m) && height_m > 0.0 && height_m < 10.0, "camera_height_m",
          "must be in (0, 10) metres");
  require(std::isfinite(pitch_deg) && std::abs(pitch_deg) < 90.0, "camera_pitch_deg",
          "must be in (-90, 90) degrees");
}

void Camera::validate() const {
  pinhole.validate();
  require(std::isfinite(depth_scale) && depth_scale > 0.0, "depth_scale", "must be positive");
  ground.validate();
  require(std::isfinite(fps) && fps > 0.0, "fps", "must be positive");
}

bool Camera::operator==(const Camera& o) const {
  return pinhole == o.pinhole && depth_scale == o.depth_scale &&
         ground.height_m == o.ground.height_m && ground.pitch_deg == o.ground.pitch_deg &&
         height_given == o.height_given && fps == o.fps && distortion == o.distortion;
}

}  // namespace orient
