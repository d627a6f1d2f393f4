#pragma once
// Internal: torso_surface_depth_m on an already validated frame (the detector calls it for every
// detection and must not re-validate a float frame each time).

#include <optional>

#include "../detector/depth_window.hpp"
#include "orient/position.hpp"

namespace orient::detail {

/// Depths nearer than `near_limit_m` (along the optical axis) are left out: something in front
/// of the person, such as another person hiding part of them.
std::optional<double> torso_surface_depth(const DepthAccess& depth, const Camera& camera,
                                          const Box& box, const PositionParams& params,
                                          double near_limit_m = 0.0);

}  // namespace orient::detail
