// orient-cli info DIR [--json]: validate a dataset completely and summarise it.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "orient/dataset.hpp"
#include "orient/depth_source.hpp"
#include "orient/labels.hpp"

namespace orient::cli {
namespace {

using Json = nlohmann::ordered_json;

struct InfoOptions {
  std::string dir;
  bool json = false;
};

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  std::size_t count = 0;
  void add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
    ++count;
  }
};

/// Valid depth over all frames, as a histogram of depth units: exact order statistics in
/// constant memory whatever the number of frames.
struct DepthStats {
  std::vector<std::uint64_t> histogram = std::vector<std::uint64_t>(65536, 0);
  std::uint64_t pixels = 0;
  std::uint64_t valid = 0;

  void add(const cv::Mat& units) {
    for (int r = 0; r < units.rows; ++r) {
      const std::uint16_t* row = units.ptr<std::uint16_t>(r);
      for (int c = 0; c < units.cols; ++c) ++histogram[row[c]];
    }
    pixels += units.total();
    valid = pixels - histogram[0];
  }
  /// The smallest depth unit u > 0 with at least `rank` valid pixels at or below it.
  int unit_at_rank(std::uint64_t rank) const {
    std::uint64_t seen = 0;
    for (int u = 1; u < 65536; ++u) {
      seen += histogram[u];
      if (seen >= rank) return u;
    }
    return 65535;
  }
};

struct LabelStats {
  std::string path;
  std::size_t frames = 0;             ///< label lines
  std::size_t frames_with_depth = 0;  ///< label lines whose frame has a depth image
  std::size_t persons = 0;
  std::size_t min_per_frame = std::numeric_limits<std::size_t>::max();
  std::size_t max_per_frame = 0;
  std::set<int> ids;
  Range orientation;
  std::size_t with_bbox = 0, with_position = 0, with_walking = 0, with_world = 0, with_joints = 0,
              with_gesture = 0;
};

struct Summary {
  DepthSourceInfo info;
  Camera camera;
  DepthStats depth;
  Range timestamps;
  std::size_t frames_with_pose = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> gaps;  ///< missing frame number ranges
  std::int64_t missing = 0;
  std::optional<LabelStats> labels;
};

LabelStats label_stats(const std::string& path, const std::vector<std::int64_t>& frames) {
  LabelStats s;
  s.path = path;
  for (const auto& [frame, label] : read_labels(path)) {
    ++s.frames;
    if (std::binary_search(frames.begin(), frames.end(), frame)) ++s.frames_with_depth;
    s.persons += label.persons.size();
    s.min_per_frame = std::min(s.min_per_frame, label.persons.size());
    s.max_per_frame = std::max(s.max_per_frame, label.persons.size());
    for (const PersonLabel& p : label.persons) {
      s.ids.insert(p.id);
      if (p.orientation_deg) s.orientation.add(*p.orientation_deg);
      s.with_bbox += p.bbox.has_value();
      s.with_position += p.position_m.has_value();
      s.with_walking += p.walking.has_value();
      s.with_world += p.world_position_m.has_value() || p.world_yaw_deg.has_value();
      s.with_joints += !p.joints.empty();
      s.with_gesture += p.gesture.has_value();
    }
  }
  return s;
}

Summary summarise(const InfoOptions& o, const GlobalOptions& g) {
  const std::unique_ptr<DepthSource> source = open_depth_source(o.dir, /*read_colour=*/true);
  Summary s;
  s.info = source->info();
  s.camera = source->camera();
  const std::vector<std::int64_t>& numbers = s.info.frame_numbers;
  for (std::size_t i = 1; i < numbers.size(); ++i) {
    if (numbers[i] > numbers[i - 1] + 1) {
      s.gaps.emplace_back(numbers[i - 1] + 1, numbers[i] - 1);
      s.missing += numbers[i] - numbers[i - 1] - 1;
    }
  }
  // The labels first: a bad line is found without waiting for every frame.
  if (!s.info.labels_path.empty()) s.labels = label_stats(s.info.labels_path, numbers);

  Progress progress("info", source->size(), g);
  DepthFrame frame;
  while (source->read(frame)) {
    s.depth.add(quantize_depth(frame, s.camera.depth_scale));
    s.timestamps.add(frame.timestamp_s);
    s.frames_with_pose += frame.world_from_camera.has_value();
    progress.update(source->position());
  }
  progress.finish();
  return s;
}

std::string gaps_text(const Summary& s, std::size_t max_shown = 5) {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < s.gaps.size() && i < max_shown; ++i) {
    const auto [a, b] = s.gaps[i];
    parts.push_back(a == b ? std::to_string(a) : fmt::format("{}-{}", a, b));
  }
  if (s.gaps.size() > max_shown) parts.push_back("...");
  return fmt::format("{}", fmt::join(parts, ", "));
}

double metres(const Summary& s, int unit) { return unit * s.camera.depth_scale; }

void print_text(const Summary& s, std::ostream& out) {
  const auto line = [&](const char* key, const std::string& value) {
    out << fmt::format("{:<17} {}\n", std::string(key) + ":", value);
  };
  const DepthSourceInfo& info = s.info;
  const PinholeCamera& p = s.camera.pinhole;
  const std::size_t n = info.frame_numbers.size();
  line("source", fmt::format("{} ({})", info.path, to_string(info.kind)));
  line("frames",
       fmt::format("{} (numbers {}..{}, {})", n, info.frame_numbers.front(),
                   info.frame_numbers.back(),
                   s.missing == 0 ? std::string("no gaps")
                                  : fmt::format("{} missing: {}", s.missing, gaps_text(s))));
  line("size", fmt::format("{}x{}", p.width, p.height));
  line("depth scale", fmt::format("{} m per unit", s.camera.depth_scale));
  if (s.depth.valid == 0) {
    line("depth", "no valid pixel in any frame");
  } else {
    line("depth", fmt::format("min {:.3f} m, median {:.3f} m, max {:.3f} m; {:.1f} % of pixels "
                              "valid",
                              metres(s, s.depth.unit_at_rank(1)),
                              metres(s, s.depth.unit_at_rank((s.depth.valid + 1) / 2)),
                              metres(s, s.depth.unit_at_rank(s.depth.valid)),
                              100.0 * static_cast<double>(s.depth.valid) /
                                  static_cast<double>(s.depth.pixels)));
  }
  line("camera", fmt::format("fx {} fy {} cx {} cy {}", p.fx, p.fy, p.cx, p.cy));
  line("mounting", fmt::format("height {} m ({}), pitch {} deg", s.camera.ground.height_m,
                               s.camera.height_given ? "camera.yaml" : "default, not given",
                               s.camera.ground.pitch_deg));
  line("timestamps",
       fmt::format("{:.3f} .. {:.3f} s ({})", s.timestamps.min, s.timestamps.max,
                   info.has_timestamps
                       ? (info.kind == DepthSourceKind::kTumRgbd ? "depth.txt" : "frames.csv")
                       : fmt::format("frame number / {} fps", s.camera.fps)));
  line("colour", info.has_colour ? "yes" : "no");
  line("poses", info.has_poses ? fmt::format("yes, {} of {} frames ({} interpolated from their "
                                             "neighbours)",
                                             s.frames_with_pose, n, info.interpolated_poses)
                               : "no");
  if (!s.labels) {
    line("labels", "none (no labels.jsonl)");
    return;
  }
  const LabelStats& l = *s.labels;
  line("labels", l.path);
  line("labelled frames", fmt::format("{} of {} ({} without labels)", l.frames_with_depth, n,
                                      n - l.frames_with_depth));
  if (l.frames > l.frames_with_depth)
    line("note",
         fmt::format("{} labelled frame(s) have no depth image", l.frames - l.frames_with_depth));
  if (l.frames == 0) return;
  line("labelled persons",
       fmt::format("{} ({} {}; {}..{} per labelled frame, mean {:.2f})", l.persons, l.ids.size(),
                   l.ids.size() == 1 ? "id" : "ids", l.min_per_frame, l.max_per_frame,
                   static_cast<double>(l.persons) / static_cast<double>(l.frames)));
  line("orientation",
       l.orientation.count == 0
           ? fmt::format("none given (0 of {} persons)", l.persons)
           : fmt::format("{} .. {} deg ({} of {} persons have one)", l.orientation.min,
                         l.orientation.max, l.orientation.count, l.persons));
  line("label fields", fmt::format("bbox {}, position {}, walking {}, world pose {}, joints {}, "
                                   "gesture {}",
                                   l.with_bbox, l.with_position, l.with_walking, l.with_world,
                                   l.with_joints, l.with_gesture));
}

Json to_json(const Summary& s) {
  const DepthSourceInfo& info = s.info;
  const PinholeCamera& p = s.camera.pinhole;
  const std::size_t n = info.frame_numbers.size();
  Json j;
  j["path"] = info.path;
  j["kind"] = to_string(info.kind);
  Json gaps = Json::array();
  for (const auto& [a, b] : s.gaps) gaps.push_back({a, b});
  j["frames"] = {{"count", n},
                 {"first", info.frame_numbers.front()},
                 {"last", info.frame_numbers.back()},
                 {"missing", s.missing},
                 {"gaps", gaps}};
  j["width"] = p.width;
  j["height"] = p.height;
  j["depth_scale"] = s.camera.depth_scale;
  if (s.depth.valid == 0) {
    j["depth_m"] = nullptr;
  } else {
    j["depth_m"] = {{"min", metres(s, s.depth.unit_at_rank(1))},
                    {"median", metres(s, s.depth.unit_at_rank((s.depth.valid + 1) / 2))},
                    {"max", metres(s, s.depth.unit_at_rank(s.depth.valid))},
                    {"valid_fraction",
                     static_cast<double>(s.depth.valid) / static_cast<double>(s.depth.pixels)}};
  }
  j["camera"] = {{"fx", p.fx},
                 {"fy", p.fy},
                 {"cx", p.cx},
                 {"cy", p.cy},
                 {"height_m", s.camera.ground.height_m},
                 {"height_given", s.camera.height_given},
                 {"pitch_deg", s.camera.ground.pitch_deg},
                 {"fps", s.camera.fps},
                 {"distortion", s.camera.distortion}};
  j["timestamps_s"] = {
      {"first", s.timestamps.min}, {"last", s.timestamps.max}, {"from_files", info.has_timestamps}};
  j["colour"] = info.has_colour;
  j["poses"] = info.has_poses;
  j["frames_with_pose"] = s.frames_with_pose;
  j["interpolated_poses"] = info.interpolated_poses;
  if (!s.labels) {
    j["labels"] = nullptr;
    return j;
  }
  const LabelStats& l = *s.labels;
  Json labels;
  labels["path"] = l.path;
  labels["frames"] = l.frames;
  labels["frames_with_depth"] = l.frames_with_depth;
  labels["frames_without_labels"] = n - l.frames_with_depth;
  labels["labels_without_depth"] = l.frames - l.frames_with_depth;
  labels["persons"] = l.persons;
  labels["ids"] = l.ids.size();
  labels["persons_per_frame"] =
      l.frames == 0 ? Json(nullptr)
                    : Json{{"min", l.min_per_frame},
                           {"mean", static_cast<double>(l.persons) / static_cast<double>(l.frames)},
                           {"max", l.max_per_frame}};
  labels["orientation_deg"] = l.orientation.count == 0 ? Json(nullptr)
                                                       : Json{{"min", l.orientation.min},
                                                              {"max", l.orientation.max},
                                                              {"count", l.orientation.count}};
  labels["fields"] = {{"bbox", l.with_bbox},       {"position_m", l.with_position},
                      {"walking", l.with_walking}, {"world", l.with_world},
                      {"joints", l.with_joints},   {"gesture", l.with_gesture}};
  j["labels"] = std::move(labels);
  return j;
}

}  // namespace

void register_info(CLI::App& app, const GlobalOptions& g) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info",
      "Read and validate every frame and label of a dataset folder or TUM RGB-D sequence "
      "and print a summary");
  cmd->add_option("DIR", options->dir, "Dataset folder (docs/formats.md) or TUM RGB-D sequence")
      ->required();
  cmd->add_flag("--json", options->json, "Print the summary as one JSON object");
  cmd->callback([options, &g] {
    const Summary s = summarise(*options, g);
    if (options->json)
      std::cout << to_json(s).dump(2) << std::endl;
    else
      print_text(s, std::cout);
  });
}

}  // namespace orient::cli
