#pragma once
// Pictures for people to look at: depth as colour, boxes with orientation arrows, contact sheets.
// Used by orient-cli (preview, overlays); all functions are pure and allocate their outputs.

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "orient/box.hpp"

namespace orient {

/// Depth (CV_16UC1 with `depth_scale`, or CV_32FC1 metres) as a BGR image: near red to far blue
/// over [near_m, far_m] (OpenCV's TURBO map reversed), no reading black.
cv::Mat colourize_depth(const cv::Mat& depth, double depth_scale, double near_m = 0.5,
                        double far_m = 6.0);

/// Draws a person on a BGR image: the box, `text` above it and, when given, the orientation as a
/// top-down arrow in a small dial at the box's top-left corner (alpha = 0 points down, toward the
/// camera; +90 points right). A second angle (e.g. the ground truth or the walking direction)
/// is drawn as a thinner arrow in the same dial.
void draw_person(cv::Mat& bgr, const Box& box, const std::string& text,
                 std::optional<double> orientation_deg, const cv::Scalar& colour,
                 std::optional<double> second_deg = std::nullopt,
                 const cv::Scalar& second_colour = {255, 255, 255});

/// Tiles BGR images of any size into a grid of `columns`, each scaled to tile_width (aspect kept),
/// with an optional caption per tile. Throws InvalidParams for columns < 1 or tile_width < 16.
cv::Mat contact_sheet(const std::vector<cv::Mat>& tiles, int columns, int tile_width,
                      const std::vector<std::string>& captions = {});

}  // namespace orient
