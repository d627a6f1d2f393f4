#pragma once
// Internal: the detector's candidate windows (propose_windows is their public face).

#include <vector>

#include "depth_window.hpp"
#include "orient/camera.hpp"
#include "orient/detector.hpp"

namespace orient::detail {

/// Throws BadInput when the frame is invalid or not of the camera's size, InvalidParams when the
/// camera is invalid.
void check_frame(const DepthFrame& frame, const Camera& camera);

/// One blob's windows: `first`, the middle body height, is scored before the others (the
/// cascade); `smaller` and `larger` are the other heights, nearest to the middle first.
struct WindowGroup {
  Box first;
  std::vector<Box> shifted;  ///< `first` moved inward from a side border that cuts the blob
  std::vector<Box> smaller, larger;
};

/// Windows from person-like blobs of the depth frame (see HogDepthDetectorParams), nearest
/// blob first, at most max_candidates windows in all.
std::vector<WindowGroup> depth_guided_windows(const DepthAccess& depth, const Camera& camera,
                                              const HogDepthDetectorParams& params);

/// The window of a person standing at (xg, yg) on the floor of G with the head top head_top_m
/// high and an upper body body_m tall, centred on column centre_x (box coordinates): the
/// projected head top is its top, the projected body its height, the layout's aspect its width.
Box window_at(const Camera& camera, double xg, double yg, double head_top_m, double body_m,
              double centre_x, const HogDepthLayout& layout);

/// The groups' windows in one list.
std::vector<Box> flatten(const std::vector<WindowGroup>& groups);

/// Every window of the blind scale pyramid inside a width x height image.
std::vector<Box> multiscale_windows(int width, int height, const Camera& camera,
                                    const HogDepthDetectorParams& params);

}  // namespace orient::detail
