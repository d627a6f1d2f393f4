#include "orient/depth_source.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "orient/angles.hpp"
#include "orient/dataset.hpp"
#include "orient/error.hpp"
#include "orient/labels.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::TempDir;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

template <typename F>
std::string bad_input_reason(F&& f, const std::string& file) {
  try {
    f();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), file);
    return e.reason();
  }
  return "no error";
}

constexpr int kW = 64, kH = 48;

Camera small_camera() {
  Camera c;
  c.pinhole = PinholeCamera{kW, kH, 50.0, 51.0, 31.5, 23.5};
  c.fps = 10.0;
  return c;
}

/// A depth image unique to frame n, in depth units, with some holes.
cv::Mat units_for(std::int64_t n) {
  cv::Mat d(kH, kW, CV_16UC1);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c)
      d.at<std::uint16_t>(r, c) =
          (r + c) % 11 == 0 ? 0 : static_cast<std::uint16_t>(1000 + 100 * n + 3 * r + c);
  return d;
}

cv::Mat colour_for(std::int64_t n) {
  return cv::Mat(kH, kW, CV_8UC3, cv::Scalar(static_cast<double>(n), 100, 200));
}

Eigen::Isometry3d pose_for(std::int64_t n) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(deg2rad(10.0 * n), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(deg2rad(-90.0), Eigen::Vector3d::UnitX()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.5 * n, -0.25, 1.2);
  return t;
}

/// What a source must deliver, frame by frame.
struct Expected {
  std::vector<std::int64_t> numbers;
  std::vector<double> timestamps_s;
  double depth_scale = 0.0;
};

// ---- builders: the same frames as an orient dataset folder and as a TUM sequence ------------

Expected build_dataset(const fs::path& dir) {
  Expected e;
  e.depth_scale = small_camera().depth_scale;
  DatasetWriter w(dir.string(), small_camera(), false, /*write_poses=*/true);
  for (const std::int64_t n : {0, 1, 5}) {  // with a gap
    DepthFrame f;
    f.number = n;
    f.timestamp_s = 0.25 * static_cast<double>(n);
    f.depth = units_for(n);
    f.colour = colour_for(n);
    f.world_from_camera = pose_for(n);
    w.write(f);
    e.numbers.push_back(n);
    e.timestamps_s.push_back(f.timestamp_s);
  }
  return e;
}

Expected build_tum(const fs::path& dir) {
  Expected e;
  e.depth_scale = kTumDepthScale;
  fs::create_directories(dir / "depth");
  fs::create_directories(dir / "rgb");
  std::string depth_txt = "# depth maps\n# file: 'rgbd_dataset_test.bag'\n# timestamp filename\n";
  std::string rgb_txt = "# color images\n# timestamp filename\n";
  std::string gt = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (std::int64_t n = 0; n < 3; ++n) {
    const double t = 1305031102.175304 + 0.033 * static_cast<double>(n);
    const std::string name = fmt::format("{:.6f}.png", t);
    cv::imwrite((dir / "depth" / name).string(), units_for(n));
    depth_txt += fmt::format("{:.6f} depth/{}\n", t, name);
    // Colour 10 ms after depth: within the 20 ms association window.
    const std::string rgb_name = fmt::format("{:.6f}.png", t + 0.01);
    cv::imwrite((dir / "rgb" / rgb_name).string(), colour_for(n));
    rgb_txt += fmt::format("{:.6f} rgb/{}\n", t + 0.01, rgb_name);
    const Eigen::Isometry3d p = pose_for(n);
    const Eigen::Quaterniond q(p.linear());
    gt += fmt::format("{:.4f} {} {} {} {} {} {} {}\n", t + 0.004, p.translation().x(),
                      p.translation().y(), p.translation().z(), q.x(), q.y(), q.z(), q.w());
    e.numbers.push_back(n);
    e.timestamps_s.push_back(std::stod(fmt::format("{:.6f}", t)));
  }
  write_file(dir / "depth.txt", depth_txt);
  write_file(dir / "rgb.txt", rgb_txt);
  write_file(dir / "groundtruth.txt", gt);
  write_camera_yaml((dir / "camera.yaml").string(), [] {
    Camera c = small_camera();
    c.depth_scale = kTumDepthScale;
    return c;
  }());
  return e;
}

// ---- the conformance suite, run over every implementation -------------------------------------

struct SourceCase {
  const char* name;
  std::function<Expected(const fs::path&)> build;
  DepthSourceKind kind;
};

void PrintTo(const SourceCase& c, std::ostream* os) { *os << c.name; }

class DepthSourceConformance : public ::testing::TestWithParam<SourceCase> {
 protected:
  void SetUp() override { expected_ = GetParam().build(dir_.path() / "src"); }
  std::unique_ptr<DepthSource> open(bool colour = true) {
    DepthSourceParams p;
    p.path = (dir_.path() / "src").string();
    p.read_colour = colour;
    return DepthSource::create(p);
  }
  TempDir dir_;
  Expected expected_;
};

TEST_P(DepthSourceConformance, DescribesItselfBeforeReading) {
  const auto src = open();
  EXPECT_EQ(src->info().kind, GetParam().kind);
  EXPECT_EQ(src->size(), expected_.numbers.size());
  EXPECT_EQ(src->position(), 0u);
  EXPECT_EQ(src->info().frame_numbers, expected_.numbers);
  EXPECT_TRUE(src->info().has_colour);
  EXPECT_TRUE(src->info().has_poses);
  EXPECT_TRUE(src->info().has_timestamps);
  EXPECT_EQ(src->camera().pinhole, small_camera().pinhole);
  EXPECT_EQ(src->camera().depth_scale, expected_.depth_scale);
}

TEST_P(DepthSourceConformance, ReadsEveryFrameInOrderThenStops) {
  const auto src = open();
  DepthFrame f;
  for (std::size_t i = 0; i < expected_.numbers.size(); ++i) {
    ASSERT_TRUE(src->read(f)) << i;
    EXPECT_EQ(src->position(), i + 1);
    const std::int64_t n = expected_.numbers[i];
    EXPECT_EQ(f.number, n);
    EXPECT_DOUBLE_EQ(f.timestamp_s, expected_.timestamps_s[i]);
    ASSERT_EQ(f.depth.type(), CV_16UC1);
    EXPECT_EQ(f.depth_scale, expected_.depth_scale);
    EXPECT_EQ(cv::norm(f.depth, units_for(n), cv::NORM_INF), 0.0) << "frame " << n;
    ASSERT_EQ(f.colour.type(), CV_8UC3);
    EXPECT_EQ(cv::norm(f.colour, colour_for(n), cv::NORM_INF), 0.0);
    ASSERT_TRUE(f.world_from_camera.has_value());
    EXPECT_TRUE(f.world_from_camera->isApprox(pose_for(n), 1e-6));
    EXPECT_NO_THROW(f.validate());
  }
  f.number = -42;
  EXPECT_FALSE(src->read(f));
  EXPECT_EQ(f.number, -42) << "read() at the end must leave the frame untouched";
  EXPECT_EQ(src->position(), src->size());
}

TEST_P(DepthSourceConformance, SeekRereadsTheSameFrame) {
  const auto src = open();
  DepthFrame a, b;
  ASSERT_TRUE(src->read(a));
  ASSERT_TRUE(src->read(a));
  src->seek(1);
  EXPECT_EQ(src->position(), 1u);
  ASSERT_TRUE(src->read(b));
  EXPECT_EQ(a.number, b.number);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  src->seek(src->size());
  EXPECT_FALSE(src->read(b));
  EXPECT_THROW(src->seek(src->size() + 1), InvalidParams);
}

TEST_P(DepthSourceConformance, ColourOnlyWhenAsked) {
  const auto src = open(/*colour=*/false);
  EXPECT_FALSE(src->info().has_colour);
  DepthFrame f;
  ASSERT_TRUE(src->read(f));
  EXPECT_TRUE(f.colour.empty());
}

TEST_P(DepthSourceConformance, ABadFrameIsReportedAndSkipped) {
  // Overwrite the second frame's PNG with an 8-bit image.
  const auto first = open();
  DepthFrame f;
  ASSERT_TRUE(first->read(f));
  ASSERT_TRUE(first->read(f));
  std::string bad_file;
  for (const auto& e : fs::recursive_directory_iterator(dir_.path() / "src" / "depth")) {
    const cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    if (!img.empty() && cv::norm(img, f.depth, cv::NORM_INF) == 0.0) bad_file = e.path().string();
  }
  ASSERT_FALSE(bad_file.empty());
  cv::imwrite(bad_file, cv::Mat(kH, kW, CV_8UC1, cv::Scalar(3)));

  const auto src = open();
  ASSERT_TRUE(src->read(f));
  EXPECT_CONTAINS(bad_input_reason([&] { src->read(f); }, bad_file), "8-bit greyscale PNG");
  EXPECT_EQ(src->position(), 2u);
  EXPECT_TRUE(src->read(f));  // carries on after the bad frame
  EXPECT_EQ(f.number, expected_.numbers[2]);
}

INSTANTIATE_TEST_SUITE_P(
    Implementations, DepthSourceConformance,
    ::testing::Values(SourceCase{"DatasetFolder", build_dataset, DepthSourceKind::kDatasetFolder},
                      SourceCase{"TumRgbd", build_tum, DepthSourceKind::kTumRgbd}),
    [](const ::testing::TestParamInfo<SourceCase>& i) { return std::string(i.param.name); });

// ---- dataset folder ---------------------------------------------------------------------------

TEST(DatasetFolder, RoundTripThroughWriterSourceAndLabels) {
  TempDir dir;
  const fs::path out = dir.path() / "ds";
  Camera cam = small_camera();
  cam.ground = GroundFrame{1.1, 12.5};
  cam.height_given = true;
  std::vector<DepthFrame> written;
  std::map<std::int64_t, FrameLabel> labels;
  {
    DatasetWriter w(out.string(), cam, false, /*write_poses=*/true);
    for (const std::int64_t n : {2, 3, 10}) {
      DepthFrame f;
      f.number = n;
      f.timestamp_s = 100.0 + n / 7.0;
      f.depth = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(1.5 + 0.1 * static_cast<double>(n)));
      f.depth.at<float>(3, 4) = 0.0f;
      f.colour = colour_for(n);
      if (n != 3) f.world_from_camera = pose_for(n);  // localisation lost on frame 3
      FrameLabel l;
      l.frame = n;
      if (n != 10) {
        PersonLabel& p = l.persons.emplace_back();
        p.id = static_cast<int>(n);
        p.bbox = Box{10.5, 4.0, 20.0, 30.25};
        p.position_m = Eigen::Vector3d(-0.3, 2.5 + 0.1 * n, 1.05);
        p.orientation_deg = -30.0 * static_cast<double>(n);
        p.walking = n == 2;
        p.world_position_m = Eigen::Vector3d(1.0 / 3.0, 2.0, 1.05);
        p.world_yaw_deg = 60.0;
        p.joints["head"] = Eigen::Vector3d(-0.3, 2.6, 1.6);
        p.joints["left_hand"] = Eigen::Vector3d(-0.55, 2.4, 0.9);
        p.gesture = 2;
      }
      w.write(f, l);
      labels[n] = l;
      written.push_back(f);
    }
  }
  const auto src = open_depth_source(out.string(), /*read_colour=*/true);
  EXPECT_EQ(src->camera(), cam);
  EXPECT_EQ(src->info().labels_path, (out / "labels.jsonl").string());
  DepthFrame f;
  for (const DepthFrame& w : written) {
    ASSERT_TRUE(src->read(f));
    EXPECT_EQ(f.number, w.number);
    EXPECT_EQ(f.timestamp_s, w.timestamp_s);
    EXPECT_EQ(cv::norm(f.depth, quantize_depth(w, cam.depth_scale), cv::NORM_INF), 0.0);
    EXPECT_NEAR(f.metres_at(0, 0), w.depth.at<float>(0, 0), 0.5 * cam.depth_scale + 1e-6);
    EXPECT_EQ(f.metres_at(4, 3), 0.0f);
    EXPECT_EQ(cv::norm(f.colour, w.colour, cv::NORM_INF), 0.0);
    // Frame 3's lost pose is interpolated between frames 2 and 10 (by timestamp, slerp): with
    // pose_for's steady turn and drive that is exactly pose_for(3).
    ASSERT_TRUE(f.world_from_camera.has_value());
    EXPECT_TRUE(f.world_from_camera->isApprox(w.world_from_camera ? *w.world_from_camera : pose_for(3),
                                              w.world_from_camera ? 1e-14 : 1e-9));
  }
  EXPECT_EQ(src->info().interpolated_poses, 1u);
  EXPECT_FALSE(src->read(f));
  EXPECT_EQ(read_labels(src->info().labels_path), labels);
}

TEST(DatasetFolder, PosesAreHeldBeforeTheFirstAndAfterTheLastPosedFrame) {
  TempDir dir;
  const fs::path out = dir.path() / "ds";
  {
    DatasetWriter w(out.string(), small_camera(), false, /*write_poses=*/true);
    for (const std::int64_t n : {0, 1, 2, 3}) {
      DepthFrame f;
      f.number = n;
      f.timestamp_s = 0.1 * static_cast<double>(n);
      f.depth = units_for(n);
      if (n == 1) f.world_from_camera = pose_for(n);
      w.write(f);
    }
  }
  const auto src = open_depth_source(out.string(), false);
  EXPECT_EQ(src->info().interpolated_poses, 3u);
  DepthFrame f;
  while (src->read(f)) {
    ASSERT_TRUE(f.world_from_camera.has_value()) << "frame " << f.number;
    EXPECT_TRUE(f.world_from_camera->isApprox(pose_for(1), 1e-14)) << "frame " << f.number;
  }
}

TEST(DatasetFolder, WithoutFramesCsvTimestampsComeFromFps) {
  TempDir dir;
  const fs::path out = dir.path() / "ds";
  build_dataset(out);
  fs::remove(out / "frames.csv");
  fs::remove_all(out / "rgb");
  write_file(out / "depth" / ".DS_Store", "hidden files are skipped");
  const auto src = open_depth_source(out.string(), /*read_colour=*/true);
  EXPECT_FALSE(src->info().has_timestamps);
  EXPECT_FALSE(src->info().has_poses);
  EXPECT_FALSE(src->info().has_colour);
  EXPECT_TRUE(src->info().labels_path.empty());
  DepthFrame f;
  src->seek(2);
  ASSERT_TRUE(src->read(f));
  EXPECT_EQ(f.number, 5);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 5.0 / small_camera().fps);
  EXPECT_FALSE(f.world_from_camera.has_value());
}

TEST(DatasetFolder, BadFoldersAreBadInputNamingThePath) {
  TempDir dir;
  const fs::path ds = dir.path() / "ds";
  const std::string missing = (dir.path() / "missing").string();
  EXPECT_EQ(bad_input_reason([&] { open_depth_source(missing); }, missing), "no such folder");

  write_file(dir.path() / "file", "x");
  EXPECT_EQ(bad_input_reason([&] { open_depth_source((dir.path() / "file").string()); },
                             (dir.path() / "file").string()),
            "is not a folder");

  fs::create_directories(ds);
  EXPECT_CONTAINS(bad_input_reason([&] { open_depth_source(ds.string()); }, ds.string()),
                  "not a dataset folder: no depth/ folder");

  fs::create_directories(ds / "depth");
  EXPECT_CONTAINS(
      bad_input_reason([&] { open_depth_source(ds.string()); }, (ds / "camera.yaml").string()),
      "missing: a dataset folder needs camera.yaml");

  write_camera_yaml((ds / "camera.yaml").string(), small_camera());
  EXPECT_CONTAINS(
      bad_input_reason([&] { open_depth_source(ds.string()); }, (ds / "depth").string()),
      "no depth frames");

  cv::imwrite((ds / "depth" / "000012.png").string(), units_for(0));
  cv::imwrite((ds / "depth" / "frame_a.png").string(), units_for(0));
  EXPECT_CONTAINS(bad_input_reason([&] { open_depth_source(ds.string()); },
                                   (ds / "depth" / "frame_a.png").string()),
                  "file name is not a frame number");
  fs::remove(ds / "depth" / "frame_a.png");

  cv::imwrite((ds / "depth" / "12.png").string(), units_for(0));
  const std::string reason = [&] {
    try {
      open_depth_source(ds.string());
    } catch (const BadInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_CONTAINS(reason, "is frame 12 as is");
  fs::remove(ds / "depth" / "12.png");

  write_file(ds / "frames.csv", "frame,timestamp_s\n11,0.5\n");
  EXPECT_CONTAINS(
      bad_input_reason([&] { open_depth_source(ds.string()); }, (ds / "frames.csv").string()),
      "no row for frame 12");
  write_file(ds / "frames.csv", "frame,timestamp_s\n12,0.5\n");

  fs::create_directories(ds / "rgb");
  EXPECT_CONTAINS(bad_input_reason([&] { open_depth_source(ds.string(), true); },
                                   (ds / "rgb" / "000012.png").string()),
                  "missing: rgb/ has no colour frame for depth frame 12");
  EXPECT_NO_THROW(open_depth_source(ds.string(), false));
}

TEST(DatasetFolder, AFrameOfTheWrongSizeIsBadInput) {
  TempDir dir;
  const fs::path ds = dir.path() / "ds";
  build_dataset(ds);
  cv::imwrite((ds / "depth" / "000001.png").string(), cv::Mat(24, 32, CV_16UC1, cv::Scalar(5)));
  const auto src = open_depth_source(ds.string());
  DepthFrame f;
  ASSERT_TRUE(src->read(f));
  EXPECT_EQ(bad_input_reason([&] { src->read(f); }, (ds / "depth" / "000001.png").string()),
            "image is 32x24, the camera is 64x48");
}

TEST(DepthSourceParams, ValidateNamesTheField) {
  DepthSourceParams p;
  EXPECT_THROW(DepthSource::create(p), InvalidParams);
  p.path = "/tmp";
  p.tum_max_time_difference_s = 0.0;
  try {
    p.validate();
    FAIL();
  } catch (const InvalidParams& e) {
    EXPECT_CONTAINS(e.what(), "tum_max_time_difference_s");
  }
}

// ---- TUM RGB-D --------------------------------------------------------------------------------

TEST(TumRgbd, DefaultsWithoutCameraYamlAndAssociationWindow) {
  TempDir dir;
  const fs::path root = dir.path() / "rgbd_dataset_freiburg1_xyz";
  fs::create_directories(root / "depth");
  fs::create_directories(root / "rgb");
  const cv::Mat d(480, 640, CV_16UC1, cv::Scalar(5000));  // 1 m in TUM units
  cv::imwrite((root / "depth" / "1.000000.png").string(), d);
  cv::imwrite((root / "depth" / "2.000000.png").string(), d);
  cv::imwrite((root / "rgb" / "1.015000.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(1)));
  cv::imwrite((root / "rgb" / "2.050000.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(2)));
  // Listed out of order: frames are numbered in time order.
  write_file(root / "depth.txt",
             "# depth\n2.000000 depth/2.000000.png\n1.000000 depth/1.000000.png\n");
  write_file(root / "rgb.txt", "# rgb\n1.015000 rgb/1.015000.png\n2.050000 rgb/2.050000.png\n");
  const auto src = open_depth_source(root.string(), /*read_colour=*/true);
  EXPECT_EQ(src->info().kind, DepthSourceKind::kTumRgbd);
  EXPECT_EQ(src->camera().pinhole, tum_default_pinhole());
  EXPECT_EQ(src->camera().pinhole, (PinholeCamera{640, 480, 525.0, 525.0, 319.5, 239.5}));
  EXPECT_EQ(src->camera().depth_scale, 1.0 / 5000.0);
  EXPECT_FALSE(src->info().has_poses);
  DepthFrame f;
  ASSERT_TRUE(src->read(f));
  EXPECT_EQ(f.number, 0);
  EXPECT_EQ(f.timestamp_s, 1.0);
  EXPECT_NEAR(f.metres_at(10, 10), 1.0f, 1e-6);
  EXPECT_EQ(f.colour.at<cv::Vec3b>(0, 0)[0], 1);  // 15 ms away: associated
  ASSERT_TRUE(src->read(f));
  EXPECT_EQ(f.number, 1);
  EXPECT_TRUE(f.colour.empty());  // 50 ms away: no colour
  EXPECT_FALSE(f.world_from_camera.has_value());
}

TEST(TumRgbd, CameraYamlWithoutDepthScaleKeepsTheTumScale) {
  TempDir dir;
  const fs::path root = dir.path() / "tum";
  build_tum(root);
  write_file(root / "camera.yaml",
             "%YAML:1.0\nimage_width: 64\nimage_height: 48\ncamera_matrix: !!opencv-matrix\n"
             "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 50, 0, 31.5, 0, 51, 23.5, 0, 0, 1 ]\n");
  EXPECT_EQ(open_depth_source(root.string())->camera().depth_scale, kTumDepthScale);
}

TEST(TumRgbd, BadListsAreBadInputNamingTheLine) {
  TempDir dir;
  const fs::path root = dir.path() / "tum";
  build_tum(root);
  write_file(root / "depth.txt", "# only comments\n");
  EXPECT_EQ(
      bad_input_reason([&] { open_depth_source(root.string()); }, (root / "depth.txt").string()),
      "lists no depth frames");
  write_file(root / "depth.txt", "# c\n1.0 depth/a.png extra\n");
  EXPECT_EQ(
      bad_input_reason([&] { open_depth_source(root.string()); }, (root / "depth.txt").string()),
      "line 2: expected 2 fields, got 3");
  write_file(root / "depth.txt", "soon depth/a.png\n");
  EXPECT_EQ(
      bad_input_reason([&] { open_depth_source(root.string()); }, (root / "depth.txt").string()),
      "line 1: 'soon' is not a number");
  write_file(root / "depth.txt", "1.0 depth/a.png\n");
  write_file(root / "groundtruth.txt", "1.0 0 0 0 0 0 0 0.5\n");
  EXPECT_CONTAINS(bad_input_reason([&] { open_depth_source(root.string()); },
                                   (root / "groundtruth.txt").string()),
                  "line 1: quaternion (qx, qy, qz, qw) has norm 0.5");
  fs::remove(root / "groundtruth.txt");
  const auto src = open_depth_source(root.string());
  DepthFrame f;
  EXPECT_EQ(bad_input_reason([&] { src->read(f); }, (root / "depth" / "a.png").string()),
            "no such file");
}

TEST(TumRgbd, ExplicitKindNeedsDepthTxt) {
  TempDir dir;
  DepthSourceParams p;
  p.path = dir.path().string();
  p.kind = DepthSourceKind::kTumRgbd;
  EXPECT_CONTAINS(
      bad_input_reason([&] { DepthSource::create(p); }, (dir.path() / "depth.txt").string()),
      "missing: a TUM RGB-D sequence lists its depth frames in depth.txt");
}

}  // namespace
}  // namespace orient
