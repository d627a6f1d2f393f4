#pragma once
// What the pipeline reports: the orient-cli run output, one JSON line per frame (docs/formats.md).

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "orient/box.hpp"

namespace orient {

/// One tracked person in one frame. Unknown values are empty and written as null.
struct PersonEstimate {
  int track_id = 0;
  bool target = false;  ///< the one person a robot should attend to (the nearest)
  Box bbox;             ///< upper-body box, pixels (w, h >= 0)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< torso centre in G, metres
  std::optional<double> orientation_deg;            ///< final tracked and fused alpha, (-180, 180]
  std::optional<Eigen::Vector3d> world_position_m;  ///< torso centre in W (with camera poses)
  std::optional<double> world_yaw_deg;              ///< psi_W (with camera poses), (-180, 180]
  std::optional<double> orientation_std_deg;        ///< standard deviation of orientation_deg, >= 0
  std::optional<double> measured_orientation_deg;   ///< this frame's raw regressor output
  std::optional<double> walking_direction_deg;      ///< theta; empty when the person is not moving
  std::optional<double> speed_mps;                  ///< floor speed, metres per second, >= 0
  /// Exact equality of every field (no tolerance).
  bool operator==(const PersonEstimate& o) const;
  bool operator!=(const PersonEstimate& o) const { return !(*this == o); }
};

/// The output for one processed frame; `persons` empty = nobody found.
struct FrameResult {
  std::int64_t frame = 0;             ///< frame number, >= 0
  std::optional<double> timestamp_s;  ///< seconds, as the source gave it
  std::vector<PersonEstimate> persons;
  bool operator==(const FrameResult& o) const {
    return frame == o.frame && timestamp_s == o.timestamp_s && persons == o.persons;
  }
  bool operator!=(const FrameResult& o) const { return !(*this == o); }
};

/// One output line, without the newline. Every field is written, null when unknown. Numbers are
/// written in the shortest form that reads back exactly, so
/// parse_result_line(format_result_line(r))
/// == r. Throws BadInput("frame <N>", ...) for a value the format cannot hold: NaN or infinite
/// numbers (unknown is an empty optional, not NaN), angles outside (-180, 180], a negative
/// orientation_std_deg, speed_mps or box size.
std::string format_result_line(const FrameResult& result);

/// Parses one output line. Unknown fields are ignored; optional values may be null or absent.
/// Throws BadInput(source, "line <line_number>: <field>: <what>") for a line that is not a JSON
/// object, a missing required field (frame, persons, track_id, target, bbox, position_m) or a
/// value of the wrong type or range (as format_result_line would refuse it).
FrameResult parse_result_line(const std::string& line, const std::string& source, int line_number);

/// Reads a whole run output file in file order (blank lines skipped, a trailing '\r' ignored).
/// Throws BadInput(path, ...) when the file cannot be read and for any bad line.
std::vector<FrameResult> read_results(const std::string& path);

/// Writes FrameResults as JSON Lines. Each line goes to the file in one write(2) (retried until
/// complete), so a killed run leaves only complete lines; a failed write cuts the file back to
/// the last complete line before it throws, so the file always reads back with read_results.
/// Not copyable; one writer per file.
class ResultWriter {
 public:
  /// Creates (truncates) `path`; "-" writes to stdout. Throws BadInput(path, ...) when the file
  /// cannot be created.
  explicit ResultWriter(const std::string& path);
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  /// Appends one line. Throws BadInput as format_result_line does (nothing written), and
  /// BadInput(path, ...) when the write fails (disk full, file size limit, closed pipe); the
  /// file then holds the lines before it (cut back where it can be: not on a pipe or device).
  void write(const FrameResult& result);
  const std::string& path() const { return path_; }
  std::size_t lines_written() const { return lines_; }

 private:
  std::string path_;
  int fd_ = -1;             ///< the file's descriptor, or 1 (stdout, not closed) for "-"
  std::uint64_t bytes_ = 0;  ///< bytes of complete lines written
  std::size_t lines_ = 0;
};

}  // namespace orient
