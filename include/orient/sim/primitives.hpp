#pragma once
// The simulator's building blocks: smooth solids in the world frame W (z up, metres), each with a
// material. Bodies, clothes, furniture and rooms are all lists of these; the renderer ray-casts them.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/matx.hpp>
#include <vector>

namespace orient::sim {

/// How a surface looks to the colour camera and to the depth sensor's emitter.
enum class Texture : std::uint8_t {
  plain,   ///< uniform colour
  face,    ///< a face (eyes, brows, nose shading, mouth) on the +forward side of an ellipsoid head
  hair,    ///< hair colour on the top and back of an ellipsoid head, skin colour on the face side
  fabric,  ///< cloth with a faint weave / stripe pattern
  wood,    ///< furniture grain
};

struct Material {
  cv::Vec3b colour_bgr{128, 128, 128};
  cv::Vec3b colour2_bgr{40, 40, 40};  ///< second colour: hair for `hair`, stripes for `fabric`
  float ir_albedo = 0.6f;             ///< reflectivity at the sensor's near-infrared, 0..1
  Texture texture = Texture::plain;
};

enum class Shape : std::uint8_t {
  ellipsoid,  ///< centre + axes (columns = orthogonal semi-axis vectors)
  capsule,    ///< round cone: spheres of radius r0 at p0 and r1 at p1 and the cone tangent to both
  box,        ///< centre + axes (columns = orthogonal half-extent vectors)
  plane,      ///< infinite plane through p0 with unit normal axes.col(2) (floor, far walls)
};

/// One solid. `owner` is 0 for the scene and k >= 1 for person k; `part` is the owner's part id.
/// For ellipsoids and boxes axes.col(0) = right, col(1) = forward, col(2) = up of the solid.
struct Primitive {
  Shape shape = Shape::ellipsoid;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();  ///< centre (ellipsoid, box), end 0 (capsule), point (plane)
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();  ///< end 1 (capsule)
  double r0 = 0.0, r1 = 0.0;                     ///< radii at p0 and p1 (capsule)
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Material material;
  int owner = 0;
  int part = 0;
};

using Solids = std::vector<Primitive>;

}  // namespace orient::sim
