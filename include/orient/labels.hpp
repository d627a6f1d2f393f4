#pragma once
// Ground truth: labels.jsonl of a dataset folder (docs/formats.md).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "orient/box.hpp"

namespace orient {

/// The 14 skeleton joints, in the order used everywhere (labels, joint error tables).
inline constexpr std::array<const char*, 14> kJointNames = {
    "head",        "neck",       "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_hand",  "right_hand",    "left_hip",       "right_hip",
    "left_knee",   "right_knee", "left_foot",     "right_foot"};

/// One labelled person. Optional fields are empty when the label does not give them
/// (the key is absent or null in the file).
struct PersonLabel {
  int id = 0;                                       ///< the person's id, stable over frames
  std::optional<Box> bbox;                          ///< upper-body box, pixels, w and h > 0
  std::optional<Eigen::Vector3d> position_m;        ///< torso centre in G, metres
  std::optional<double> orientation_deg;            ///< alpha, relative to the camera, (-180, 180]
  std::optional<bool> walking;                      ///< whether the person is walking
  std::optional<Eigen::Vector3d> world_position_m;  ///< torso centre in W, metres
  std::optional<double> world_yaw_deg;              ///< psi_W, (-180, 180]
  /// Joint positions in G, metres, keyed by name (normally kJointNames; other names are kept).
  std::map<std::string, Eigen::Vector3d> joints;
  std::optional<int> gesture;  ///< gesture class id
  /// Exact equality of every field (no tolerance).
  bool operator==(const PersonLabel& o) const;
  bool operator!=(const PersonLabel& o) const { return !(*this == o); }
};

/// One labelled frame; `persons` empty = nobody in it.
struct FrameLabel {
  std::int64_t frame = 0;  ///< frame number, >= 0
  std::vector<PersonLabel> persons;
  bool operator==(const FrameLabel& o) const { return frame == o.frame && persons == o.persons; }
  bool operator!=(const FrameLabel& o) const { return !(*this == o); }
};

/// Parses one labels.jsonl line (`{"frame": N, "persons": [...]}`).
/// Unknown fields are ignored; null means "not given". "frame" (an integer >= 0), "persons" (an
/// array) and each person's "id" (an integer) are required. Throws BadInput(source,
/// "line <line_number>: <field>: <what>") for a line that is not a JSON object, a missing required
/// field or a value of the wrong type or range (a bbox that is not 4 numbers with w, h > 0, a
/// position that is not 3 numbers, an angle outside (-180, 180]).
FrameLabel parse_label_line(const std::string& line, const std::string& source, int line_number);

/// One line of labels.jsonl, without the newline. Every field is written, null when not given
/// ("joints": null when there are none). Numbers are written in the shortest form that reads back
/// exactly, so parse_label_line(format_label_line(l)) == l. Throws BadInput("frame <N>", ...)
/// for a value the format cannot hold (NaN or infinite numbers, angles outside (-180, 180]).
std::string format_label_line(const FrameLabel& label);

/// Reads a whole labels.jsonl, keyed by frame number. Blank lines are skipped and a trailing
/// '\r' is ignored. Throws BadInput(path, ...) when the file cannot be read, for any bad line
/// (as parse_label_line) and for a frame labelled on two lines.
std::map<std::int64_t, FrameLabel> read_labels(const std::string& path);

}  // namespace orient
