#pragma once
// One depth frame as it flows through the pipeline.

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

namespace orient {

struct DepthFrame {
  std::int64_t number = 0;  ///< frame number (from the file name in a dataset folder)
  double timestamp_s = 0.0;
  /// CV_16UC1 (value x depth_scale = metres along z) or CV_32FC1 (metres). 0 = no reading.
  cv::Mat depth;
  double depth_scale = 0.001;  ///< metres per unit for CV_16UC1; ignored for CV_32FC1
  cv::Mat colour;              ///< optional CV_8UC3 BGR registered to depth, else empty
  std::optional<Eigen::Isometry3d> world_from_camera;  ///< T_W_C when poses are known

  int width() const { return depth.cols; }
  int height() const { return depth.rows; }
  /// Depth in metres at (x, y); 0 for no reading. No bounds check beyond the Mat's own.
  float metres_at(int x, int y) const {
    return depth.type() == CV_16UC1 ? static_cast<float>(depth.at<std::uint16_t>(y, x) * depth_scale)
                                    : depth.at<float>(y, x);
  }
  /// The whole frame as CV_32FC1 metres (0 = no reading).
  cv::Mat metres() const;
  /// Throws BadInput(source, reason) when the frame is empty, of the wrong type, has a colour
  /// frame of another size, or a non-positive depth_scale. Float frames must be sanitised first.
  void validate(const std::string& source = "depth frame") const;
};

/// The part of the image the sensor sees: the bounding rectangle of the columns and rows of
/// `depth` (CV_16UC1 or CV_32FC1, 0 = no reading) that hold a reading, every 4th row and column
/// examined. Structured-light cameras leave bands without depth at the image's edges (a Kinect
/// v1's registered depth: about columns 0-18 and 594-639), and a person cut by such a band is
/// cut by the view as much as one cut by the image border. The whole image when nothing is read.
cv::Rect sensor_region(const cv::Mat& depth);

/// A float depth frame with every NaN, Inf or negative value set to 0 (no reading), the ROS and
/// PCL convention for invalid depth. Returns the number of values replaced through `replaced`.
cv::Mat sanitize_float_depth(const cv::Mat& depth_m, int* replaced = nullptr);

}  // namespace orient
