#pragma once
// What the renderer knows per pixel before any sensor effect: the input of a SensorModel.

#include <opencv2/core/mat.hpp>

namespace orient::sim {

struct RenderedFrame {
  cv::Mat depth_m;        ///< CV_32FC1: true z along the optical axis, metres; 0 = ray hit nothing
  cv::Mat ir_albedo;      ///< CV_32FC1: near-infrared reflectivity 0..1 of the visible surface
  cv::Mat cos_incidence;  ///< CV_32FC1: |cos| of the angle between the pixel ray and the normal
  cv::Mat owner;          ///< CV_16UC1: 0 = scene, k = person k (Primitive::owner)
  cv::Mat colour;         ///< CV_8UC3 BGR with shading; empty unless colour was asked for
};

}  // namespace orient::sim
