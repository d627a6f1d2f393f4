#pragma once
// The files of a dataset folder (docs/formats.md): camera.yaml, frames.csv, depth and colour
// PNGs, and the DatasetWriter that produces a whole folder. Reading a folder frame by frame is
// the DepthSource's job (orient/depth_source.hpp); these are its building blocks.

#include <Eigen/Geometry>
#include <cstdint>
#include <fstream>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/labels.hpp"

namespace orient {

/// metres per depth unit when camera.yaml has no depth_scale (Kinect v1 / OpenNI millimetres).
inline constexpr double kDefaultDepthScale = 0.001;

// ---- camera.yaml ------------------------------------------------------------------------------

/// Reads a camera description in one of these forms (detected from the content):
///  - OpenCV cv::FileStorage YAML (first line `%YAML:1.0`), as in docs/formats.md: image_width,
///    image_height, camera_matrix (!!opencv-matrix or {rows, cols, data}), optional depth_scale,
///    camera_height_m, camera_pitch_deg, fps, distortion_coefficients;
///  - a ROS camera_info YAML (camera_calibration_parsers): image_width, image_height,
///    camera_matrix {rows, cols, data}, distortion_coefficients {data};
///  - a sensor_msgs/CameraInfo message dump (`rostopic echo` / `ros2 topic echo`): width,
///    height, K or k (9 numbers), D or d.
/// The orient keys (depth_scale, camera_height_m, camera_pitch_deg, fps) are read in every form.
/// Absent values take their defaults: depth_scale = `default_depth_scale`, height 1.2 m with
/// Camera::height_given = false, pitch 0, fps 30, no distortion.
/// Throws BadInput(path, reason) when the file cannot be read or parsed, camera_matrix (K) or
/// the image size is missing, a value has the wrong type, or the camera fails Camera::validate()
/// (e.g. a zero, negative or NaN focal length).
Camera read_camera_yaml(const std::string& path, double default_depth_scale = kDefaultDepthScale);

/// Writes `camera` as OpenCV FileStorage YAML that read_camera_yaml reads back equal (numbers in
/// their shortest exact form). camera_height_m is written only when camera.height_given.
/// Throws InvalidParams when camera.validate() fails and BadInput(path, ...) when the file
/// cannot be written.
void write_camera_yaml(const std::string& path, const Camera& camera);

// ---- frames.csv -------------------------------------------------------------------------------

/// One row of frames.csv.
struct FrameInfo {
  std::int64_t frame = 0;             ///< frame number, >= 0
  std::optional<double> timestamp_s;  ///< empty when the cell is empty
  /// T_W_C (a point p in C is R p + t in W); empty when the file has no pose columns or the
  /// row's pose cells are empty (e.g. the robot's localisation was lost).
  std::optional<Eigen::Isometry3d> world_from_camera;
};

/// The contents of a frames.csv.
struct FramesCsv {
  bool has_poses = false;         ///< the header has the columns tx,ty,tz,qx,qy,qz,qw
  std::vector<FrameInfo> frames;  ///< in increasing frame order, no duplicates
};

/// Reads frames.csv: header `frame,timestamp_s` or `frame,timestamp_s,tx,ty,tz,qx,qy,qz,qw`,
/// then one row per frame (any order; returned sorted). A pose is all seven cells or none.
/// Quaternions within 1e-3 of unit length are normalised. Throws BadInput(path, "line N: ...")
/// for another header, a wrong number of cells, a cell that is not a number, a duplicate frame,
/// a quaternion whose norm is off by more than 1e-3, or timestamps that decrease as the frame
/// number increases.
FramesCsv read_frames_csv(const std::string& path);

/// One data row of frames.csv without the newline (numbers in shortest exact form; empty cells
/// for absent values). Throws InvalidParams for a pose whose linear part is not a rotation.
std::string format_frames_csv_row(const FrameInfo& info, bool with_pose);

/// The header line matching format_frames_csv_row, without the newline.
std::string frames_csv_header(bool with_pose);

/// Writes a whole frames.csv. Throws BadInput(path, ...) when it cannot be written.
void write_frames_csv(const std::string& path, const FramesCsv& table);

// ---- images -----------------------------------------------------------------------------------

/// The frame number of a frame file name: "000012.png" -> 12. Empty unless the name is
/// decimal digits followed by ".png" (at most 18 digits).
std::optional<std::int64_t> frame_number_from_file_name(const std::string& name);

/// The file name of a frame: 12 -> "000012.png" (six digits, more when needed).
std::string frame_file_name(std::int64_t frame);

/// Reads a depth PNG: 16-bit single-channel, returned as CV_16UC1 in depth units. When
/// `expected` is given the image must be expected->width x expected->height. The PNG's chunk
/// structure and checksums are verified before decoding, so a truncated or damaged file is
/// reported as such (and libpng prints nothing). Throws BadInput(path, reason) naming what the
/// file is, e.g. "8-bit greyscale PNG, expected 16-bit single-channel depth",
/// "truncated PNG: ...", "image is 320x240, the camera is 640x480", "no such file".
cv::Mat read_depth_png(const std::string& path, const PinholeCamera* expected = nullptr);

/// Reads a colour PNG as 8-bit BGR (CV_8UC3); greyscale and BGRA are converted. When
/// `expected_size` is not empty the image must have that size (the depth frame's). Throws
/// BadInput(path, reason) as read_depth_png does, e.g. for a 16-bit file.
cv::Mat read_colour_png(const std::string& path, const cv::Size& expected_size = {});

/// A frame's depth in units of `depth_scale` metres, CV_16UC1: float metres and 16-bit frames of
/// another scale are converted with rounding to the nearest unit and clamped to 65535; 0 (no
/// reading) stays 0. Throws BadInput as DepthFrame::validate does, and InvalidParams for a
/// non-positive depth_scale.
cv::Mat quantize_depth(const DepthFrame& frame, double depth_scale);

// ---- writing a dataset folder -----------------------------------------------------------------

/// Writes a dataset folder frame by frame: camera.yaml and frames.csv when constructed, then per
/// write() the frames.csv row, the labels.jsonl line (if any) and the depth (and colour) PNG,
/// each flushed, the PNGs written under a hidden temporary name and renamed into place. An
/// interrupted run therefore leaves a valid dataset: every depth PNG is complete and has its
/// row (frames.csv and labels.jsonl may hold the one frame whose PNG was not finished; readers
/// ignore rows of frames that have no depth PNG).
///
/// Layout: `<dir>/camera.yaml`, `depth/%06d.png`, `rgb/%06d.png` (only when frames carry
/// colour), `frames.csv` (pose columns when `write_poses`), `labels.jsonl` (only when labels are
/// written). Not copyable; not thread-safe.
class DatasetWriter {
 public:
  /// Creates `dir` (and parents) and writes camera.yaml and the frames.csv header.
  /// `overwrite` = false refuses a `dir` that exists and is not empty (BadInput(dir, "exists and
  /// is not empty; use --force")); true first removes the dataset files a previous run wrote
  /// there (camera.yaml, frames.csv, labels.jsonl and the numbered PNGs in depth/ and rgb/),
  /// leaving anything else alone. `write_poses` adds the pose columns to frames.csv. Throws
  /// InvalidParams when camera.validate() fails, BadInput(path, ...) when a file or folder
  /// cannot be created.
  DatasetWriter(const std::string& dir, const Camera& camera, bool overwrite = false,
                bool write_poses = false);
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  /// Appends one frame. Frame numbers must increase from call to call; the depth must be of the
  /// camera's size (float metres are quantised with the camera's depth_scale, see
  /// quantize_depth); colour is written when not empty and must then be present on every frame;
  /// the pose is written when the writer writes poses (empty cells when the frame has none).
  /// Throws BadInput(dir or file, reason) for a frame that breaks these rules or a failed write;
  /// the dataset on disk stays valid.
  void write(const DepthFrame& frame);
  /// As write(frame), also appending `label` to labels.jsonl; label.frame must equal
  /// frame.number.
  void write(const DepthFrame& frame, const FrameLabel& label);

  const std::string& dir() const { return dir_; }
  const Camera& camera() const { return camera_; }
  std::size_t frames_written() const { return frames_written_; }

 private:
  void write_frame(const DepthFrame& frame, const FrameLabel* label);

  std::string dir_;
  Camera camera_;
  bool write_poses_ = false;
  std::ofstream frames_csv_;
  std::ofstream labels_;
  std::optional<std::int64_t> last_frame_;
  std::optional<bool> colour_;  ///< whether frames carry colour, fixed by the first frame
  std::size_t frames_written_ = 0;
};

}  // namespace orient
