#include "orient/depth_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "orient/dataset.hpp"
#include "orient/error.hpp"

namespace orient {
namespace fs = std::filesystem;
namespace {

/// One frame to read: both kinds of folder reduce to a list of these.
struct Entry {
  std::int64_t number = 0;
  double timestamp_s = 0.0;
  std::string depth_file;
  std::string colour_file;  ///< empty = no colour for this frame
  std::optional<Eigen::Isometry3d> pose;
};

// Gives frames without a pose of their own one from their neighbours in time (the whole list is
// known, so a gap is bridged rather than held): translation linear, rotation slerp, by
// timestamp; before the first or after the last posed frame the nearest pose is held. Counts
// them into `info`.
void fill_missing_poses(std::vector<Entry>& entries, DepthSourceInfo& info) {
  if (!info.has_poses) return;
  std::vector<std::size_t> posed;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].pose) posed.push_back(i);
  if (posed.empty()) return;
  auto next = posed.begin();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].pose) {
      ++next;
      continue;
    }
    ++info.interpolated_poses;
    if (next == posed.begin() || next == posed.end()) {
      entries[i].pose = entries[next == posed.begin() ? posed.front() : posed.back()].pose;
      continue;
    }
    const Entry& a = entries[*(next - 1)];
    const Entry& b = entries[*next];
    const double span = b.timestamp_s - a.timestamp_s;
    const double f = span > 0.0 ? std::clamp((entries[i].timestamp_s - a.timestamp_s) / span, 0.0, 1.0)
                                : 0.0;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(a.pose->linear())
                     .slerp(f, Eigen::Quaterniond(b.pose->linear()))
                     .toRotationMatrix();
    t.translation() = (1.0 - f) * a.pose->translation() + f * b.pose->translation();
    entries[i].pose = t;
  }
}

class FolderDepthSource final : public DepthSource {
 public:
  FolderDepthSource(Camera camera, DepthSourceInfo info, std::vector<Entry> entries)
      : camera_(std::move(camera)), info_(std::move(info)), entries_(std::move(entries)) {}

  bool read(DepthFrame& out) override {
    if (pos_ >= entries_.size()) return false;
    const Entry& e = entries_[pos_++];
    DepthFrame f;
    f.number = e.number;
    f.timestamp_s = e.timestamp_s;
    f.depth = read_depth_png(e.depth_file, &camera_.pinhole);
    f.depth_scale = camera_.depth_scale;
    if (!e.colour_file.empty()) f.colour = read_colour_png(e.colour_file, f.depth.size());
    f.world_from_camera = e.pose;
    f.validate(e.depth_file);
    out = std::move(f);
    return true;
  }

  const Camera& camera() const override { return camera_; }
  std::size_t size() const override { return entries_.size(); }
  std::size_t position() const override { return pos_; }
  void seek(std::size_t index) override {
    if (index > entries_.size())
      throw InvalidParams(fmt::format("DepthSource::seek: index {} is beyond the {} frames", index,
                                      entries_.size()));
    pos_ = index;
  }
  const DepthSourceInfo& info() const override { return info_; }

 private:
  Camera camera_;
  DepthSourceInfo info_;
  std::vector<Entry> entries_;
  std::size_t pos_ = 0;
};

std::string str(const fs::path& p) { return p.string(); }

void require_folder(const fs::path& p) {
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (!fs::exists(st)) throw BadInput(str(p), "no such folder");
  if (!fs::is_directory(st)) throw BadInput(str(p), "is not a folder");
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool is_folder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

/// Frame number -> file for the numbered PNGs of a folder. Hidden files (a writer's temporaries,
/// editor and OS droppings) are skipped; anything else that is not <number>.png is an error.
std::map<std::int64_t, fs::path> list_frames(const fs::path& dir) {
  std::map<std::int64_t, fs::path> frames;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw BadInput(str(dir), "cannot list folder: " + ec.message());
  for (const fs::directory_entry& e : it) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    const std::optional<std::int64_t> n = frame_number_from_file_name(name);
    if (!n)
      throw BadInput(str(e.path()),
                     "file name is not a frame number (expected <number>.png, e.g. 000012.png)");
    const auto [pos, inserted] = frames.emplace(*n, e.path());
    if (!inserted)
      throw BadInput(str(e.path()), fmt::format("is frame {} as is {}", *n, str(pos->second)));
  }
  return frames;
}

std::unique_ptr<DepthSource> open_dataset_folder(const fs::path& root,
                                                 const DepthSourceParams& params) {
  const fs::path depth_dir = root / "depth";
  if (!is_folder(depth_dir))
    throw BadInput(str(root),
                   "not a dataset folder: no depth/ folder (and no depth.txt of a TUM RGB-D "
                   "sequence)");
  const fs::path camera_file = root / "camera.yaml";
  if (!fs::exists(camera_file))
    throw BadInput(str(camera_file), "missing: a dataset folder needs camera.yaml");
  Camera camera = read_camera_yaml(str(camera_file));

  const std::map<std::int64_t, fs::path> depth = list_frames(depth_dir);
  if (depth.empty()) throw BadInput(str(depth_dir), "no depth frames (<number>.png files)");

  DepthSourceInfo info;
  info.kind = DepthSourceKind::kDatasetFolder;
  info.path = str(root);

  std::map<std::int64_t, FrameInfo> rows;
  const fs::path csv = root / "frames.csv";
  const bool has_csv = fs::exists(csv);
  if (has_csv) {
    FramesCsv table = read_frames_csv(str(csv));
    info.has_poses = table.has_poses;
    for (FrameInfo& f : table.frames) {
      info.has_timestamps = info.has_timestamps || f.timestamp_s.has_value();
      rows.emplace(f.frame, std::move(f));
    }
  }

  std::map<std::int64_t, fs::path> colour;
  const fs::path rgb_dir = root / "rgb";
  if (params.read_colour && is_folder(rgb_dir)) {
    colour = list_frames(rgb_dir);
    info.has_colour = true;
  }

  std::vector<Entry> entries;
  entries.reserve(depth.size());
  for (const auto& [number, file] : depth) {
    Entry e;
    e.number = number;
    e.depth_file = str(file);
    e.timestamp_s = static_cast<double>(number) / camera.fps;
    if (has_csv) {
      const auto row = rows.find(number);
      if (row == rows.end())
        throw BadInput(str(csv), fmt::format("no row for frame {} ({})", number, str(file)));
      if (row->second.timestamp_s) e.timestamp_s = *row->second.timestamp_s;
      e.pose = row->second.world_from_camera;
    }
    if (info.has_colour) {
      const auto c = colour.find(number);
      if (c == colour.end())
        throw BadInput(str(rgb_dir / frame_file_name(number)),
                       fmt::format("missing: rgb/ has no colour frame for depth frame {}", number));
      e.colour_file = str(c->second);
    }
    info.frame_numbers.push_back(number);
    entries.push_back(std::move(e));
  }
  if (is_file(root / "labels.jsonl")) info.labels_path = str(root / "labels.jsonl");
  fill_missing_poses(entries, info);
  return std::make_unique<FolderDepthSource>(std::move(camera), std::move(info),
                                             std::move(entries));
}

// ---- TUM RGB-D --------------------------------------------------------------------------------

/// The data lines of a TUM list file, split into whitespace-separated fields; '#' lines skipped.
std::vector<std::pair<int, std::vector<std::string>>> read_tum_lines(const fs::path& file,
                                                                     std::size_t fields) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw BadInput(str(file), "cannot open file");
  std::vector<std::pair<int, std::vector<std::string>>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream ss(line);
    std::vector<std::string> tokens;
    for (std::string t; ss >> t;) tokens.push_back(t);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (tokens.size() != fields)
      throw BadInput(str(file),
                     fmt::format("line {}: expected {} fields, got {}", n, fields, tokens.size()));
    out.emplace_back(n, std::move(tokens));
  }
  return out;
}

double tum_number(const fs::path& file, int line, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v))
    throw BadInput(str(file), fmt::format("line {}: '{}' is not a number", line, text));
  return v;
}

/// (timestamp, path) of a depth.txt or rgb.txt, sorted by time.
std::vector<std::pair<double, fs::path>> read_tum_list(const fs::path& root, const char* name) {
  const fs::path file = root / name;
  std::vector<std::pair<double, fs::path>> list;
  for (const auto& [line, t] : read_tum_lines(file, 2))
    list.emplace_back(tum_number(file, line, t[0]), root / t[1]);
  std::stable_sort(list.begin(), list.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return list;
}

/// Index of the element of `times` (sorted) nearest to t, if within max_dt.
template <typename T, typename Time>
std::optional<std::size_t> nearest(const std::vector<T>& items, Time&& time_of, double t,
                                   double max_dt) {
  const auto it = std::lower_bound(items.begin(), items.end(), t,
                                   [&](const T& a, double v) { return time_of(a) < v; });
  std::optional<std::size_t> best;
  double best_dt = max_dt;
  for (auto c = (it == items.begin() ? it : it - 1); c != items.end() && c <= it; ++c) {
    const double dt = std::abs(time_of(*c) - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<std::size_t>(c - items.begin());
    }
  }
  return best;
}

std::unique_ptr<DepthSource> open_tum(const fs::path& root, const DepthSourceParams& params) {
  if (!is_file(root / "depth.txt"))
    throw BadInput(str(root / "depth.txt"),
                   "missing: a TUM RGB-D sequence lists its depth frames in depth.txt");
  Camera camera;
  if (fs::exists(root / "camera.yaml")) {
    camera = read_camera_yaml(str(root / "camera.yaml"), kTumDepthScale);
  } else {
    camera.pinhole = tum_default_pinhole();
    camera.depth_scale = kTumDepthScale;
  }
  const auto depth = read_tum_list(root, "depth.txt");
  if (depth.empty()) throw BadInput(str(root / "depth.txt"), "lists no depth frames");

  DepthSourceInfo info;
  info.kind = DepthSourceKind::kTumRgbd;
  info.path = str(root);
  info.has_timestamps = true;

  std::vector<std::pair<double, fs::path>> rgb;
  if (params.read_colour && is_file(root / "rgb.txt")) {
    rgb = read_tum_list(root, "rgb.txt");
    info.has_colour = true;
  }
  struct Pose {
    double t;
    Eigen::Isometry3d pose;
  };
  std::vector<Pose> poses;
  const fs::path gt = root / "groundtruth.txt";
  if (is_file(gt)) {
    info.has_poses = true;
    for (const auto& [line, f] : read_tum_lines(gt, 8)) {
      double v[8];
      for (int i = 0; i < 8; ++i) v[i] = tum_number(gt, line, f[i]);
      Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
      if (std::abs(q.norm() - 1.0) > 1e-3)
        throw BadInput(str(gt), fmt::format("line {}: quaternion (qx, qy, qz, qw) has norm {:.6g}, "
                                            "expected a unit quaternion",
                                            line, q.norm()));
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.linear() = q.normalized().toRotationMatrix();
      t.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
      poses.push_back({v[0], t});
    }
    std::stable_sort(poses.begin(), poses.end(),
                     [](const Pose& a, const Pose& b) { return a.t < b.t; });
  }

  const double max_dt = params.tum_max_time_difference_s;
  std::vector<Entry> entries;
  entries.reserve(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) {
    Entry e;
    e.number = static_cast<std::int64_t>(i);
    e.timestamp_s = depth[i].first;
    e.depth_file = str(depth[i].second);
    const auto by_time = [](const auto& x) { return x.first; };
    if (const auto c = nearest(rgb, by_time, e.timestamp_s, max_dt))
      e.colour_file = str(rgb[*c].second);
    if (const auto p = nearest(
            poses, [](const Pose& x) { return x.t; }, e.timestamp_s, max_dt))
      e.pose = poses[*p].pose;
    info.frame_numbers.push_back(e.number);
    entries.push_back(std::move(e));
  }
  if (is_file(root / "labels.jsonl")) info.labels_path = str(root / "labels.jsonl");
  fill_missing_poses(entries, info);
  return std::make_unique<FolderDepthSource>(std::move(camera), std::move(info),
                                             std::move(entries));
}

}  // namespace

const char* to_string(DepthSourceKind kind) {
  switch (kind) {
    case DepthSourceKind::kAuto:
      return "auto";
    case DepthSourceKind::kDatasetFolder:
      return "dataset folder";
    case DepthSourceKind::kTumRgbd:
      return "TUM RGB-D";
  }
  return "unknown";
}

PinholeCamera tum_default_pinhole() { return PinholeCamera{640, 480, 525.0, 525.0, 319.5, 239.5}; }

void DepthSourceParams::validate() const {
  if (path.empty()) throw InvalidParams("DepthSourceParams.path must not be empty");
  if (!(std::isfinite(tum_max_time_difference_s) && tum_max_time_difference_s > 0.0))
    throw InvalidParams(
        "DepthSourceParams.tum_max_time_difference_s must be a positive number "
        "of seconds");
  if (kind != DepthSourceKind::kAuto && kind != DepthSourceKind::kDatasetFolder &&
      kind != DepthSourceKind::kTumRgbd)
    throw InvalidParams("DepthSourceParams.kind is not a DepthSourceKind");
}

std::unique_ptr<DepthSource> DepthSource::create(const Params& params) {
  params.validate();
  const fs::path root(params.path);
  require_folder(root);
  DepthSourceKind kind = params.kind;
  if (kind == DepthSourceKind::kAuto)
    kind =
        is_file(root / "depth.txt") ? DepthSourceKind::kTumRgbd : DepthSourceKind::kDatasetFolder;
  return kind == DepthSourceKind::kTumRgbd ? open_tum(root, params)
                                           : open_dataset_folder(root, params);
}

std::unique_ptr<DepthSource> open_depth_source(const std::string& path, bool read_colour) {
  DepthSourceParams params;
  params.path = path;
  params.read_colour = read_colour;
  return DepthSource::create(params);
}

}  // namespace orient
