#pragma once
// The orientation regressor stage (000 sections 2.3-2.5): one person's upper-body box in a depth
// frame -> the person's orientation alpha (docs/formats.md) with an uncertainty. Several
// implementations sit behind OrientationRegressor: the 000 document's own method on the three
// depth profiles (orient/profile_regressor.hpp) and the default (orient/hog_regressor.hpp).

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"

namespace orient {

/// One person's orientation as one frame shows it.
struct OrientationEstimate {
  /// alpha: the yaw of the chest's facing direction relative to the camera (docs/formats.md),
  /// degrees in (-180, 180]; 0 = facing the camera, +90 = facing image right.
  double orientation_deg = 0.0;
  /// One standard deviation of orientation_deg, degrees (> 0).
  double std_deg = 0.0;
  /// truncated_view(frame, box): the person is partly out of view, the estimate rests
  /// on a partial crop and std_deg is widened accordingly.
  bool truncated = false;
};

/// Whether an orientation estimate for `box` rests on a partial view of the person: the box
/// touches a side of what the sensor sees (sensor_region: the image border, or a band without
/// depth at it) or the image's top or bottom. A Kinect's band at the top only takes a near
/// person's head top and leaves the silhouette whole, so it does not count.
/// `view` is the frame's sensor_region, for callers that have it already.
inline bool truncated_view(const cv::Rect& view, int image_height, const Box& box,
                           double margin_px = 1.0) {
  return touches_border(box, cv::Rect(view.x, 0, view.width, image_height), margin_px);
}
inline bool truncated_view(const DepthFrame& frame, const Box& box, double margin_px = 1.0) {
  return truncated_view(sensor_region(frame.depth), frame.height(), box, margin_px);
}

/// A stage that estimates a person's orientation from their box in a depth frame.
class OrientationRegressor {
 public:
  virtual ~OrientationRegressor() = default;
  OrientationRegressor(const OrientationRegressor&) = delete;
  OrientationRegressor& operator=(const OrientationRegressor&) = delete;

  /// The orientation of the person in `box` (pixels, the upper-body box of docs/formats.md).
  /// Empty when the box holds too little of the person to say (no valid depth, a box almost
  /// entirely outside the image). Throws BadInput when the frame is invalid
  /// (DepthFrame::validate) or its size is not the camera's. Const and keeps nothing between
  /// calls: one regressor may serve several threads.
  virtual std::optional<OrientationEstimate> estimate(const DepthFrame& frame,
                                                      const Camera& camera,
                                                      const Box& box) const = 0;

  /// A short name for reports, e.g. "profile-svc" or "hog-svr".
  virtual std::string name() const = 0;

 protected:
  OrientationRegressor() = default;
};

/// One frame's labelled people, for training a regressor.
struct OrientationTrainingFrame {
  DepthFrame frame;
  Camera camera;
  std::vector<Box> boxes;                ///< ground-truth upper-body boxes
  std::vector<double> orientations_deg;  ///< alpha of each box, same order and size
};

/// Returns frame `index` (0 .. frame_count - 1), called once per frame in increasing order, so
/// frames can be loaded or rendered on demand instead of held in memory.
using OrientationFrameLoader = std::function<OrientationTrainingFrame(std::size_t index)>;
/// Called after each frame of feature collection (done, total) and once before the SVM runs
/// (total, total).
using OrientationTrainingProgress = std::function<void(std::size_t done, std::size_t total)>;

}  // namespace orient
