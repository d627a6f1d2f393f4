#pragma once
// The front/back cue (000 section 2.3): a frontal face found by OpenCV's Haar cascade inside the
// head part of a person's upper-body box, on the colour frame, says the person faces the camera.
// Depth contours hardly tell chest from back; a face does. docs/orientation-tracking.md has the
// measured hit rate per orientation.

#include <memory>
#include <optional>
#include <string>

#include "orient/box.hpp"
#include "orient/depth_frame.hpp"

namespace orient {

struct FaceCueParams {
  /// The Haar cascade XML (OpenCV's haarcascade_frontalface_*.xml). Empty = the first
  /// haarcascade_frontalface_alt2.xml found in /usr/share/opencv4/haarcascades,
  /// /usr/local/share/opencv4/haarcascades, /usr/share/opencv/haarcascades (Debian package
  /// opencv-data): on the simulator's faces it finds more than _default.xml and, unlike it, no
  /// false faces on the torso (docs/orientation-tracking.md).
  std::string cascade_path;
  /// The head part of the upper-body box searched, as fractions of the box's height from its
  /// top; the full width is searched. The box runs from the head top to the hips (~0.85 m), the
  /// face sits in its top ~25 %.
  double head_top_rel = 0.0;
  double head_bottom_rel = 0.35;
  /// Face sizes looked for, as fractions of the box's height: a face (~0.15-0.2 m) is ~0.2 of
  /// the box's ~0.85 m.
  double min_face_rel = 0.12;
  double max_face_rel = 0.35;
  /// The head region is scaled down so that the smallest face looked for is this many pixels
  /// (a little above the cascades' 20-24 px window): a near person's large head is searched
  /// at low resolution, which is faster and finds as many faces.
  double min_face_px = 30.0;
  /// cv::CascadeClassifier::detectMultiScale's scaleFactor (> 1) and minNeighbors (>= 0):
  /// finer steps find more faces, more neighbours reject more false ones.
  double scale_factor = 1.1;
  int min_neighbours = 3;
  /// Equalise the head region's histogram first, as OpenCV's face sample does for whole
  /// images. Off: on a head-sized region it stretches hair and background contrast and finds
  /// fewer faces (17 instead of 20 of the 24 frontal static frames at min_face_px 24).
  bool equalize_histogram = false;

  /// Throws InvalidParams naming the field.
  void validate() const;
};

/// What the cue found in one box.
struct FaceCueResult {
  bool face_found = false;
  Box face;  ///< the largest face, pixels in the frame; empty when none was found
};

class FaceCue {
 public:
  using Params = FaceCueParams;
  virtual ~FaceCue() = default;
  FaceCue(const FaceCue&) = delete;
  FaceCue& operator=(const FaceCue&) = delete;

  /// Loads the cascade. Throws InvalidParams naming the field for invalid params, BadInput
  /// naming the path when the cascade file is missing or not a cascade (or, with an empty
  /// cascade_path, naming the folders searched).
  static std::unique_ptr<FaceCue> create(const FaceCueParams& params = {});

  /// Looks for a face in the head part of `box` (pixels, the upper-body box) on frame.colour.
  /// Empty when the frame has no colour image or the head region lies outside the image.
  /// Throws BadInput for a non-finite box or a colour image that is not CV_8UC3 of the depth
  /// frame's size.
  /// Thread-safe (calls are serialised: OpenCV's cascade is not const).
  virtual std::optional<FaceCueResult> detect(const DepthFrame& frame, const Box& box) const = 0;

  /// Whether a face was found. True means the person faces the camera (on the simulator: only
  /// at |alpha| <= 30 degrees, never with the back turned); false says little, as the frontal
  /// cascade misses most faces turned by 30 degrees or more (docs/orientation-tracking.md).
  /// Empty as for detect().
  std::optional<bool> facing_camera(const DepthFrame& frame, const Box& box) const;

  /// The cascade file in use.
  virtual const std::string& cascade_path() const = 0;

 protected:
  FaceCue() = default;
};

}  // namespace orient
