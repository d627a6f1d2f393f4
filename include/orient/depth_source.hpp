#pragma once
// The pipeline's first stage: depth frames, one at a time, from a recorded folder.
//
// Two kinds of folder are read (docs/formats.md):
//  - an orient dataset folder: camera.yaml, depth/<number>.png, optional rgb/, frames.csv;
//  - a TUM RGB-D sequence: depth.txt and rgb.txt ("timestamp path" lines), depth/ and rgb/ PNGs
//    with depth in units of 1/5000 m, optional groundtruth.txt and camera.yaml.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"

namespace orient {

/// What a DepthSource reads.
enum class DepthSourceKind {
  kAuto,           ///< detect: a folder with depth.txt is TUM RGB-D, otherwise a dataset folder
  kDatasetFolder,  ///< an orient dataset folder
  kTumRgbd,        ///< a TUM RGB-D benchmark sequence
};

/// "auto", "dataset folder", "TUM RGB-D".
const char* to_string(DepthSourceKind kind);

/// TUM RGB-D intrinsics used when a TUM folder has no camera.yaml: the ROS / OpenNI default
/// 525 / 525 / 319.5 / 239.5 that the benchmark recommends for its pre-registered depth images
/// (the per-sensor fr1/fr2/fr3 calibrations describe the raw colour camera).
PinholeCamera tum_default_pinhole();

/// metres per depth unit of TUM RGB-D depth PNGs (1/5000).
inline constexpr double kTumDepthScale = 1.0 / 5000.0;

struct DepthSourceParams {
  std::string path;  ///< the folder to read
  DepthSourceKind kind = DepthSourceKind::kAuto;
  bool read_colour = false;  ///< also load colour frames into DepthFrame::colour
  /// TUM: a colour frame (and a ground-truth pose) belongs to a depth frame when their
  /// timestamps differ by at most this, seconds (the benchmark's associate.py default).
  double tum_max_time_difference_s = 0.02;
  /// Throws InvalidParams naming the field: empty path, non-positive or non-finite time
  /// difference, kind out of range.
  void validate() const;
};

/// Facts about a source, known once it is open (before any frame is read).
struct DepthSourceInfo {
  DepthSourceKind kind = DepthSourceKind::kDatasetFolder;  ///< never kAuto
  std::string path;                                        ///< the folder
  std::vector<std::int64_t> frame_numbers;  ///< every frame, in reading order (increasing)
  bool has_colour = false;      ///< frames carry colour (a colour folder exists and read_colour)
  bool has_poses = false;       ///< the source has camera poses (frames.csv pose columns, TUM
                                ///< groundtruth.txt)
  /// Frames without a pose of their own in a source with poses: each gets one interpolated
  /// between the nearest earlier and later frames with a pose (translation linearly, rotation
  /// by slerp, by timestamp), or before the first or after the last such frame the nearest pose
  /// held, so that a gap in the robot's localisation never makes people jump.
  std::size_t interpolated_poses = 0;
  bool has_timestamps = false;  ///< timestamps come from the files (else frame number / fps)
  std::string labels_path;      ///< the folder's labels.jsonl when it exists, else empty
};

/// Depth frames from a folder, in increasing frame order.
///
/// Opening lists the folder and reads its small files (camera.yaml, frames.csv, TUM lists) but
/// no image; read() loads and validates one frame at a time: every depth frame must be a 16-bit
/// single-channel PNG of the camera's size (colour: 8-bit, same size). Frames come out as
/// CV_16UC1 with depth_scale = camera().depth_scale. Not thread-safe; one reader per source.
class DepthSource {
 public:
  using Params = DepthSourceParams;

  /// Validates `params` (InvalidParams) and opens the folder. Throws BadInput(path, reason) when
  /// the folder is missing or is neither kind, camera.yaml is missing or bad, depth/ is empty or
  /// holds a file whose name is not a frame number, frames.csv lacks a depth frame's row, a TUM
  /// list is malformed, or a requested colour frame is missing.
  static std::unique_ptr<DepthSource> create(const Params& params);

  virtual ~DepthSource() = default;
  DepthSource(const DepthSource&) = delete;
  DepthSource& operator=(const DepthSource&) = delete;

  /// Reads the next frame into `out` (all fields overwritten). Returns false at the end, leaving
  /// `out` untouched. Throws BadInput(file, reason) for a frame that is unreadable or invalid;
  /// position() has then moved past it, so a caller may report it and carry on.
  virtual bool read(DepthFrame& out) = 0;

  /// Intrinsics, depth scale and mounting, valid for every frame.
  virtual const Camera& camera() const = 0;

  /// The number of frames in total.
  virtual std::size_t size() const = 0;

  /// The index (0-based, in reading order) of the frame the next read() returns; size() at the
  /// end.
  virtual std::size_t position() const = 0;

  /// Moves to the frame of index `index` (0..size()); throws InvalidParams beyond size().
  virtual void seek(std::size_t index) = 0;

  virtual const DepthSourceInfo& info() const = 0;

 protected:
  DepthSource() = default;
};

/// DepthSource::create with the kind detected and default params otherwise.
std::unique_ptr<DepthSource> open_depth_source(const std::string& path, bool read_colour = false);

}  // namespace orient
