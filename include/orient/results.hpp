#pragma once
// What the pipeline reports: the orient-cli run output, one JSON line per frame (docs/formats.md).

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "orient/box.hpp"

namespace orient {

/// One tracked person in one frame. Unknown values are empty and written as null.
struct PersonEstimate {
  int track_id = 0;
  bool target = false;  ///< the one person a robot should attend to (the nearest)
  Box bbox;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< torso centre in G
  std::optional<double> orientation_deg;                 ///< final tracked and fused alpha
  std::optional<Eigen::Vector3d> world_position_m;
  std::optional<double> world_yaw_deg;
  std::optional<double> orientation_std_deg;
  std::optional<double> measured_orientation_deg;  ///< this frame's raw regressor output
  std::optional<double> walking_direction_deg;
  std::optional<double> speed_mps;
  bool operator==(const PersonEstimate& o) const;
};

struct FrameResult {
  std::int64_t frame = 0;
  std::optional<double> timestamp_s;
  std::vector<PersonEstimate> persons;
  bool operator==(const FrameResult& o) const {
    return frame == o.frame && timestamp_s == o.timestamp_s && persons == o.persons;
  }
};

/// One output line, without the newline.
std::string format_result_line(const FrameResult& result);
/// Parses one output line; throws BadInput(source, "line N: ...").
FrameResult parse_result_line(const std::string& line, const std::string& source, int line_number);

/// Writes FrameResults as JSON Lines, flushing every line so that a killed run leaves only
/// complete lines. Throws BadInput naming the file when it cannot be opened or written.
class ResultWriter {
 public:
  explicit ResultWriter(const std::string& path);  ///< "-" writes to stdout
  void write(const FrameResult& result);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream file_;
};

}  // namespace orient
