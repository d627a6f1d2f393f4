#pragma once
// Pictures for people to look at: depth as colour, boxes with orientation arrows, contact sheets,
// confusion matrices and angles over time.
// Used by orient-cli (preview, overlays); all functions are pure and allocate their outputs.

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <utility>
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

/// A confusion matrix as a picture: counts[truth][estimate] (square), each cell shaded by its
/// share of its row and labelled with its count; `labels` name the rows/columns (as many as
/// the matrix). Throws InvalidParams for a non-square matrix or a label count that differs.
cv::Mat draw_confusion_matrix(const std::vector<std::vector<std::size_t>>& counts,
                              const std::vector<std::string>& labels, const std::string& title);

/// One curve of an angle-over-time plot: (time or frame, angle in degrees) points.
struct AngleSeries {
  std::string name;
  cv::Scalar colour;
  std::vector<std::pair<double, double>> points;
  bool dots = false;  ///< dots instead of a line (a line is broken where it wraps at +-180)
};

/// Angles (-180..180, wrapped) against time, width x height pixels, with a legend.
/// Throws InvalidParams when width < 200 or height < 100.
cv::Mat plot_angles(const std::vector<AngleSeries>& series, const std::string& title,
                    const std::string& x_label, int width = 1000, int height = 360);

}  // namespace orient
