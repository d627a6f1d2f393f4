#pragma once
// Ground truth: labels.jsonl of a dataset folder (docs/formats.md).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "orient/box.hpp"

namespace orient {

/// The 14 skeleton joints, in the order used everywhere (labels, joint error tables).
inline constexpr std::array<const char*, 14> kJointNames = {
    "head",      "neck",      "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_hand", "right_hand",  "left_hip",       "right_hip",
    "left_knee", "right_knee", "left_foot",    "right_foot"};

/// One labelled person. Optional fields are empty when the label does not give them.
struct PersonLabel {
  int id = 0;
  std::optional<Box> bbox;                         ///< upper-body box, pixels
  std::optional<Eigen::Vector3d> position_m;       ///< torso centre in G
  std::optional<double> orientation_deg;           ///< alpha, relative to the camera
  std::optional<bool> walking;
  std::optional<Eigen::Vector3d> world_position_m; ///< in W
  std::optional<double> world_yaw_deg;             ///< psi_W
  std::map<std::string, Eigen::Vector3d> joints;   ///< in G, by kJointNames
  std::optional<int> gesture;
  bool operator==(const PersonLabel& o) const;
};

/// One labelled frame; `persons` empty = nobody in it.
struct FrameLabel {
  std::int64_t frame = 0;
  std::vector<PersonLabel> persons;
  bool operator==(const FrameLabel& o) const { return frame == o.frame && persons == o.persons; }
};

/// Parses one labels.jsonl line. Throws BadInput(source, "line N: ...") naming what is wrong.
/// Unknown fields are ignored; null means "not given".
FrameLabel parse_label_line(const std::string& line, const std::string& source, int line_number);

/// One line of labels.jsonl, without the newline.
std::string format_label_line(const FrameLabel& label);

/// Reads a whole labels.jsonl (blank lines skipped), keyed by frame number.
std::map<std::int64_t, FrameLabel> read_labels(const std::string& path);

}  // namespace orient
