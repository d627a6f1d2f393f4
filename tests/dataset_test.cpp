#include "orient/dataset.hpp"

#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::TempDir;

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The reason of the BadInput `f` throws (and checks that it names `file`), or "no error".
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

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

const char* const kContractCamera = R"(%YAML:1.0
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 525., 0., 319.5, 0., 526., 239.5, 0., 0., 1. ]
depth_scale: 0.001        # metres per depth unit (TUM RGB-D uses 0.0002)
camera_height_m: 1.2      # optional
camera_pitch_deg: 10.5    # optional: positive = looking down
fps: 15                   # optional
)";

// ---- camera.yaml ------------------------------------------------------------------------------

TEST(CameraYaml, ReadsTheContractForm) {
  TempDir dir;
  write_file(dir.file("camera.yaml"), kContractCamera);
  const Camera c = read_camera_yaml(dir.file("camera.yaml"));
  EXPECT_EQ(c.pinhole, (PinholeCamera{640, 480, 525.0, 526.0, 319.5, 239.5}));
  EXPECT_EQ(c.depth_scale, 0.001);
  EXPECT_TRUE(c.height_given);
  EXPECT_EQ(c.ground.height_m, 1.2);
  EXPECT_EQ(c.ground.pitch_deg, 10.5);
  EXPECT_EQ(c.fps, 15.0);
  EXPECT_TRUE(c.distortion.empty());
}

TEST(CameraYaml, AbsentOptionalValuesTakeTheirDefaults) {
  TempDir dir;
  write_file(dir.file("camera.yaml"),
             "%YAML:1.0\nimage_width: 320\nimage_height: 240\ncamera_matrix: !!opencv-matrix\n"
             "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 300, 0, 160, 0, 300, 120, 0, 0, 1 ]\n");
  const Camera c = read_camera_yaml(dir.file("camera.yaml"));
  EXPECT_EQ(c.depth_scale, kDefaultDepthScale);
  EXPECT_FALSE(c.height_given);
  EXPECT_EQ(c.ground.height_m, 1.2);
  EXPECT_EQ(c.ground.pitch_deg, 0.0);
  EXPECT_EQ(c.fps, 30.0);
  EXPECT_EQ(read_camera_yaml(dir.file("camera.yaml"), 0.0002).depth_scale, 0.0002);
}

TEST(CameraYaml, WriteThenReadIsEqual) {
  TempDir dir;
  Camera c;
  c.pinhole = PinholeCamera{424, 240, 1.0 / 3.0 * 1000.0, 211.73, 212.1234567890123, 119.5};
  c.depth_scale = 0.0002;
  c.ground.height_m = 0.5342;
  c.ground.pitch_deg = -8.211;
  c.height_given = true;
  c.fps = 29.97;
  c.distortion = {0.1, -0.25, 1e-5, 0.0, 3.0};
  write_camera_yaml(dir.file("camera.yaml"), c);
  EXPECT_EQ(read_camera_yaml(dir.file("camera.yaml")), c);
  c.height_given = false;
  c.ground.height_m = 1.2;
  c.distortion.clear();
  write_camera_yaml(dir.file("camera.yaml"), c);
  EXPECT_EQ(read_camera_yaml(dir.file("camera.yaml")), c);
  EXPECT_EQ(read_file(dir.file("camera.yaml")).find("camera_height_m"), std::string::npos);
  EXPECT_EQ(read_file(dir.file("camera.yaml")).rfind("%YAML:1.0\n", 0), 0u);
}

TEST(CameraYaml, WriteRefusesAnInvalidCamera) {
  TempDir dir;
  Camera c;
  c.pinhole.fx = 0.0;
  EXPECT_THROW(write_camera_yaml(dir.file("camera.yaml"), c), InvalidParams);
}

TEST(CameraYaml, ReadsARosCameraInfoFile) {
  const Camera c = read_camera_yaml(std::string(ORIENT_TEST_DATA_DIR) + "/ros_camera_info.yaml");
  EXPECT_EQ(c.pinhole.width, 640);
  EXPECT_EQ(c.pinhole.height, 480);
  EXPECT_EQ(c.pinhole.fx, 570.3422241210938);
  EXPECT_EQ(c.pinhole.fy, 570.3422241210938);
  EXPECT_EQ(c.pinhole.cx, 319.5);
  EXPECT_EQ(c.pinhole.cy, 239.5);
  EXPECT_EQ(c.distortion, std::vector<double>(5, 0.0));
  EXPECT_EQ(c.depth_scale, kDefaultDepthScale);
}

TEST(CameraYaml, ReadsARos1CameraInfoMessageDump) {
  const Camera c =
      read_camera_yaml(std::string(ORIENT_TEST_DATA_DIR) + "/camera_info_ros1_echo.yaml");
  EXPECT_EQ(c.pinhole, (PinholeCamera{640, 480, 525.0, 525.0, 319.5, 239.5}));
  EXPECT_EQ(c.distortion.size(), 5u);
}

TEST(CameraYaml, ReadsARos2CameraInfoMessageDump) {
  const Camera c =
      read_camera_yaml(std::string(ORIENT_TEST_DATA_DIR) + "/camera_info_ros2_echo.yaml");
  EXPECT_EQ(c.pinhole, (PinholeCamera{320, 240, 285.5, 286.0, 160.25, 120.75}));
  EXPECT_EQ(c.distortion, (std::vector<double>{0.1, -0.2, 0.0, 0.0, 0.0}));
}

TEST(CameraYaml, ReadsFlowMappingsAndRosFilesGivenAYamlHeader) {
  TempDir dir;
  write_file(dir.file("a.yaml"),
             "image_width: 64  # comment\nimage_height: 48\n"
             "camera_matrix: {rows: 3, cols: 3, data: [50, 0, 31.5,\n    0, 51, 23.5, 0, 0, 1]}\n"
             "depth_scale: 0.0005\n");
  const Camera a = read_camera_yaml(dir.file("a.yaml"));
  EXPECT_EQ(a.pinhole, (PinholeCamera{64, 48, 50.0, 51.0, 31.5, 23.5}));
  EXPECT_EQ(a.depth_scale, 0.0005);
  // OpenCV's parser fails on the "---" of a message dump; the file is still read.
  write_file(dir.file("b.yaml"), "%YAML:1.0\n" + read_file(std::string(ORIENT_TEST_DATA_DIR) +
                                                           "/camera_info_ros1_echo.yaml"));
  EXPECT_EQ(read_camera_yaml(dir.file("b.yaml")).pinhole.fx, 525.0);
}

struct BadCamera {
  const char* text;
  const char* reason;
};

void PrintTo(const BadCamera& c, std::ostream* os) { *os << c.reason; }

class CameraYamlBad : public ::testing::TestWithParam<BadCamera> {};

TEST_P(CameraYamlBad, IsBadInputNamingTheFileAndReason) {
  TempDir dir;
  const std::string path = dir.file("camera.yaml");
  write_file(path, GetParam().text);
  EXPECT_CONTAINS(bad_input_reason([&] { read_camera_yaml(path); }, path), GetParam().reason);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CameraYamlBad,
    ::testing::Values(
        BadCamera{"%YAML:1.0\nimage_width: 640\nimage_height: 480\ndepth_scale: 0.001\n",
                  "no camera_matrix"},
        BadCamera{
            "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
            "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 0., 0., 319.5, 0., 525., 239.5, 0., "
            "0., 1. ]\n",
            "camera_matrix: fx = 0 is not a positive focal length"},
        BadCamera{
            "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
            "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 525., 0., 319.5, 0., -5., 239.5, 0., "
            "0., 1. ]\n",
            "fy = -5 is not a positive focal length"},
        BadCamera{
            "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
            "   rows: 3\n   cols: 3\n   dt: d\n   data: [ .nan, 0., 319.5, 0., 525., 239.5, 0., "
            "0., 1. ]\n",
            "fx = NaN is not a positive focal length"},
        BadCamera{"height: 480\nwidth: 640\nK: [0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
                  "K: fx = 0 is not a positive focal length"},
        BadCamera{"%YAML:1.0\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [1, 0, "
                  "1, 0, 1, 1, 0, 0, 1]}\n",
                  "no image_width"},
        BadCamera{"image_width: 640\nimage_height: 0\nK: [1, 0, 1, 0, 1, 1, 0, 0, 1]\n",
                  "image_height: expected a positive integer"},
        BadCamera{"image_width: 640\nimage_height: 480\nK: [1, 0, 1, 0, 1, 1, 0, 0]\n",
                  "K: expected 9 numbers (3x3), got 8"},
        BadCamera{"image_width: 640\nimage_height: 480\nK: [1, 0, 1, 0, 1, 1, 0, 0, 1]\n"
                  "depth_scale: millimetres\n",
                  "depth_scale: expected a number, got 'millimetres'"},
        BadCamera{"image_width: 640\nimage_height: 480\nK: [1, 0, 1, 0, 1, 1, 0, 0, 1]\n"
                  "depth_scale: 0\n",
                  "depth_scale must be positive"},
        BadCamera{"image_width: 640\nimage_height: 480\nK: [1, 0, 1, 0, 1, 1, 0, 0, 2]\n",
                  "expected a pinhole matrix"},
        BadCamera{"%YAML:1.0\nimage_width: [640\n", "YAML line"},
        BadCamera{"image_width 640\n", "YAML line 1: expected 'key: value'"},
        BadCamera{"", "empty file"}));

TEST(CameraYaml, MissingFileOrFolderIsBadInput) {
  TempDir dir;
  EXPECT_EQ(
      bad_input_reason([&] { read_camera_yaml(dir.file("nope.yaml")); }, dir.file("nope.yaml")),
      "no such file");
  EXPECT_CONTAINS(
      bad_input_reason([&] { read_camera_yaml(dir.path().string()); }, dir.path().string()),
      "is a folder");
}

// ---- frames.csv -------------------------------------------------------------------------------

Eigen::Isometry3d pose(double tx, double ty, double tz, double yaw_deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // The contract's example (level camera looking along W's +y) turned by yaw about W's z.
  const Eigen::Quaterniond level(0.7071067811865476, -0.7071067811865476, 0.0, 0.0);
  t.linear() =
      (Eigen::AngleAxisd(deg2rad(yaw_deg), Eigen::Vector3d::UnitZ()) * level).toRotationMatrix();
  t.translation() = Eigen::Vector3d(tx, ty, tz);
  return t;
}

TEST(FramesCsv, WriteThenReadWithPoses) {
  TempDir dir;
  FramesCsv table;
  table.has_poses = true;
  table.frames.push_back({0, 0.0, pose(0, 0, 1.2, 0)});
  table.frames.push_back({1, 1.0 / 30.0, std::nullopt});
  table.frames.push_back({5, 1305031102.160407, pose(1.5, -2.25, 1.2, 135.0)});
  write_frames_csv(dir.file("frames.csv"), table);
  const FramesCsv back = read_frames_csv(dir.file("frames.csv"));
  EXPECT_TRUE(back.has_poses);
  ASSERT_EQ(back.frames.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.frames[i].frame, table.frames[i].frame);
    EXPECT_EQ(back.frames[i].timestamp_s, table.frames[i].timestamp_s);
    ASSERT_EQ(back.frames[i].world_from_camera.has_value(),
              table.frames[i].world_from_camera.has_value());
    if (back.frames[i].world_from_camera) {
      EXPECT_TRUE(
          back.frames[i].world_from_camera->isApprox(*table.frames[i].world_from_camera, 1e-14));
    }
  }
  EXPECT_EQ(read_file(dir.file("frames.csv")).substr(0, 40),
            "frame,timestamp_s,tx,ty,tz,qx,qy,qz,qw\n0");
}

TEST(FramesCsv, ContractExampleQuaternion) {
  TempDir dir;
  write_file(dir.file("frames.csv"),
             "frame,timestamp_s,tx,ty,tz,qx,qy,qz,qw\n0,0.0,0,0,1.2,-0.7071068,0,0,0.7071068\n");
  const FramesCsv t = read_frames_csv(dir.file("frames.csv"));
  const Eigen::Isometry3d& p = *t.frames.at(0).world_from_camera;
  // The optical axis (camera z) is W's +y, camera y (down) is W's -z.
  EXPECT_TRUE((p.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  EXPECT_TRUE((p.linear() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-6));
  EXPECT_NEAR(p.translation().z(), 1.2, 1e-15);
  EXPECT_NEAR(Eigen::Quaterniond(p.linear()).norm(), 1.0, 1e-12);
}

TEST(FramesCsv, TimestampsOnlySortedAndWithEmptyCells) {
  TempDir dir;
  write_file(dir.file("frames.csv"), "frame,timestamp_s\r\n2,0.2\r\n0,\r\n1,0.1\r\n\r\n");
  const FramesCsv t = read_frames_csv(dir.file("frames.csv"));
  EXPECT_FALSE(t.has_poses);
  ASSERT_EQ(t.frames.size(), 3u);
  EXPECT_EQ(t.frames[0].frame, 0);
  EXPECT_FALSE(t.frames[0].timestamp_s.has_value());
  EXPECT_EQ(t.frames[2].timestamp_s, 0.2);
}

TEST(FramesCsv, NormalisesATinyQuaternionDeviation) {
  TempDir dir;
  write_file(dir.file("frames.csv"),
             "frame,timestamp_s,tx,ty,tz,qx,qy,qz,qw\n0,0,1,2,3,0,0,0,1.0005\n");
  const Eigen::Isometry3d p = *read_frames_csv(dir.file("frames.csv")).frames[0].world_from_camera;
  EXPECT_TRUE(p.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

struct BadCsv {
  const char* text;
  const char* reason;
};

void PrintTo(const BadCsv& c, std::ostream* os) { *os << c.reason; }

class FramesCsvBad : public ::testing::TestWithParam<BadCsv> {};

TEST_P(FramesCsvBad, IsBadInputNamingTheLine) {
  TempDir dir;
  const std::string path = dir.file("frames.csv");
  write_file(path, GetParam().text);
  EXPECT_CONTAINS(bad_input_reason([&] { read_frames_csv(path); }, path), GetParam().reason);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, FramesCsvBad,
    ::testing::Values(
        BadCsv{"frame,time\n0,0\n", "line 1: header is 'frame,time'"},
        BadCsv{"frame,timestamp_s,x,y,z\n", "line 1: header"}, BadCsv{"", "empty file"},
        BadCsv{"frame,timestamp_s\n0,0,5\n", "line 2: 3 cells, the header has 2"},
        BadCsv{"frame,timestamp_s\nzero,0\n", "line 2: frame 'zero' is not an integer"},
        BadCsv{"frame,timestamp_s\n0,soon\n", "line 2: timestamp_s 'soon' is not a number"},
        BadCsv{"frame,timestamp_s\n0,0\n1,0.1\n0,0.2\n", "line 4: frame 0 is listed twice"},
        BadCsv{"frame,timestamp_s\n0,1.0\n1,0.5\n", "line 3: frame 1 has timestamp_s 0.5, earlier"},
        BadCsv{"frame,timestamp_s,tx,ty,tz,qx,qy,qz,qw\n0,0,1,2,3,0,0,0,0.9\n",
               "line 2: quaternion (qx, qy, qz, qw) = (0, 0, 0, 0.9) has norm 0.9"},
        BadCsv{"frame,timestamp_s,tx,ty,tz,qx,qy,qz,qw\n0,0,1,2,3,,,,\n",
               "line 2: a pose needs all of"}));

TEST(FramesCsv, RowOfANonRigidPoseIsRefused) {
  FrameInfo f;
  f.world_from_camera = Eigen::Isometry3d::Identity();
  f.world_from_camera->linear() *= 2.0;
  EXPECT_THROW(format_frames_csv_row(f, true), InvalidParams);
  EXPECT_EQ(format_frames_csv_row(FrameInfo{3, 0.5, std::nullopt}, true), "3,0.5,,,,,,,");
  EXPECT_EQ(format_frames_csv_row(FrameInfo{3, std::nullopt, std::nullopt}, false), "3,");
}

// ---- images -----------------------------------------------------------------------------------

TEST(FrameFiles, NumbersFromNames) {
  EXPECT_EQ(frame_number_from_file_name("000012.png"), 12);
  EXPECT_EQ(frame_number_from_file_name("7.png"), 7);
  EXPECT_EQ(frame_number_from_file_name("1234567.png"), 1234567);
  EXPECT_FALSE(frame_number_from_file_name("frame12.png"));
  EXPECT_FALSE(frame_number_from_file_name("12.jpg"));
  EXPECT_FALSE(frame_number_from_file_name(".png"));
  EXPECT_FALSE(frame_number_from_file_name("-1.png"));
  EXPECT_FALSE(frame_number_from_file_name("12.png.part"));
  EXPECT_FALSE(frame_number_from_file_name("1234567890123456789.png"));
  EXPECT_EQ(frame_file_name(12), "000012.png");
  EXPECT_EQ(frame_file_name(1234567), "1234567.png");
}

cv::Mat depth_image(int w, int h) {
  cv::Mat d(h, w, CV_16UC1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      d.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(500 + 37 * r + c);
  d.at<std::uint16_t>(0, 0) = 0;
  return d;
}

TEST(DepthPng, ReadsA16BitPngUnchanged) {
  TempDir dir;
  const cv::Mat d = depth_image(64, 48);
  ASSERT_TRUE(cv::imwrite(dir.file("d.png"), d));
  const PinholeCamera cam{64, 48, 50, 50, 31.5, 23.5};
  const cv::Mat back = read_depth_png(dir.file("d.png"), &cam);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, d, cv::NORM_INF), 0.0);
}

struct BadPng {
  const char* name;
  std::function<void(const std::string&)> make;
  const char* reason;
};

void PrintTo(const BadPng& c, std::ostream* os) { *os << c.name; }

class DepthPngBad : public ::testing::TestWithParam<BadPng> {};

void truncate_half(const std::string& path) {
  const std::string bytes = read_file(path);
  write_file(path, bytes.substr(0, bytes.size() / 2));
}

TEST_P(DepthPngBad, IsBadInputSayingWhatTheFileIs) {
  TempDir dir;
  const std::string path = dir.file("000003.png");
  GetParam().make(path);
  const PinholeCamera cam{64, 48, 50, 50, 31.5, 23.5};
  ::testing::internal::CaptureStderr();
  const std::string reason = bad_input_reason([&] { read_depth_png(path, &cam); }, path);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_CONTAINS(reason, GetParam().reason);
  EXPECT_EQ(printed, "") << "libpng or OpenCV printed to stderr";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DepthPngBad,
    ::testing::Values(
        BadPng{
            "EightBit",
            [](const std::string& p) { cv::imwrite(p, cv::Mat(48, 64, CV_8UC1, cv::Scalar(9))); },
            "8-bit greyscale PNG, expected 16-bit single-channel depth"},
        BadPng{"Rgb",
               [](const std::string& p) {
                 cv::imwrite(p, cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
               },
               "8-bit RGB PNG, expected 16-bit single-channel depth"},
        BadPng{"SixteenBitRgb",
               [](const std::string& p) {
                 cv::imwrite(p, cv::Mat(48, 64, CV_16UC3, cv::Scalar(1, 2, 3)));
               },
               "16-bit RGB PNG, expected 16-bit single-channel depth"},
        BadPng{"Truncated",
               [](const std::string& p) {
                 cv::imwrite(p, depth_image(64, 48));
                 truncate_half(p);
               },
               "truncated PNG: the file ends inside its IDAT chunk"},
        BadPng{"Corrupt",
               [](const std::string& p) {
                 cv::imwrite(p, depth_image(64, 48));
                 std::string b = read_file(p);
                 b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 0x55);
                 write_file(p, b);
               },
               "corrupt PNG: checksum error in its IDAT chunk"},
        BadPng{"WrongSize", [](const std::string& p) { cv::imwrite(p, depth_image(32, 24)); },
               "image is 32x24, the camera is 64x48"},
        BadPng{"NotPng", [](const std::string& p) { write_file(p, "P5\n64 48\n255\n"); },
               "not a PNG file"},
        BadPng{"Empty", [](const std::string& p) { write_file(p, ""); }, "empty file"},
        BadPng{"Missing", [](const std::string&) {}, "no such file"}),
    [](const ::testing::TestParamInfo<BadPng>& i) { return std::string(i.param.name); });

TEST(ColourPng, ConvertsGreyAndBgraToBgr) {
  TempDir dir;
  cv::imwrite(dir.file("g.png"), cv::Mat(48, 64, CV_8UC1, cv::Scalar(77)));
  const cv::Mat g = read_colour_png(dir.file("g.png"), {64, 48});
  ASSERT_EQ(g.type(), CV_8UC3);
  EXPECT_EQ(g.at<cv::Vec3b>(5, 5), cv::Vec3b(77, 77, 77));
  cv::imwrite(dir.file("a.png"), cv::Mat(48, 64, CV_8UC4, cv::Scalar(10, 20, 30, 128)));
  const cv::Mat a = read_colour_png(dir.file("a.png"), {64, 48});
  ASSERT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(a.at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
}

TEST(ColourPng, RejectsSixteenBitAndWrongSize) {
  TempDir dir;
  cv::imwrite(dir.file("d.png"), depth_image(64, 48));
  EXPECT_CONTAINS(bad_input_reason([&] { read_colour_png(dir.file("d.png")); }, dir.file("d.png")),
                  "16-bit greyscale PNG, expected 8-bit colour");
  cv::imwrite(dir.file("c.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_CONTAINS(bad_input_reason(
                      [&] {
                        read_colour_png(dir.file("c.png"), {32, 24});
                      },
                      dir.file("c.png")),
                  "image is 64x48, the depth frame is 32x24");
}

// ---- quantize_depth ---------------------------------------------------------------------------

TEST(QuantizeDepth, RoundsClampsAndKeepsZero) {
  DepthFrame f;
  f.depth = cv::Mat(1, 5, CV_32FC1);
  f.depth.at<float>(0, 0) = 0.0f;
  f.depth.at<float>(0, 1) = 1.0004f;
  f.depth.at<float>(0, 2) = 1.0006f;
  f.depth.at<float>(0, 3) = 100.0f;
  f.depth.at<float>(0, 4) = 0.0001f;
  const cv::Mat u = quantize_depth(f, 0.001);
  ASSERT_EQ(u.type(), CV_16UC1);
  EXPECT_EQ(u.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(u.at<std::uint16_t>(0, 1), 1000);
  EXPECT_EQ(u.at<std::uint16_t>(0, 2), 1001);
  EXPECT_EQ(u.at<std::uint16_t>(0, 3), 65535);
  EXPECT_EQ(u.at<std::uint16_t>(0, 4), 0);
}

TEST(QuantizeDepth, RescalesSixteenBitFramesOfAnotherScale) {
  DepthFrame f;
  f.depth = (cv::Mat_<std::uint16_t>(1, 3) << 0, 5000, 5003);
  f.depth_scale = 0.0002;
  const cv::Mat u = quantize_depth(f, 0.001);
  EXPECT_EQ(u.at<std::uint16_t>(0, 1), 1000);
  EXPECT_EQ(u.at<std::uint16_t>(0, 2), 1001);
  EXPECT_EQ(quantize_depth(f, 0.0002).data, f.depth.data);  // same scale: no copy
  EXPECT_THROW(quantize_depth(f, 0.0), InvalidParams);
  f.depth = cv::Mat(2, 2, CV_32FC1, cv::Scalar(-1.0));
  EXPECT_THROW(quantize_depth(f, 0.001), BadInput);
}

// ---- DatasetWriter ----------------------------------------------------------------------------

Camera small_camera() {
  Camera c;
  c.pinhole = PinholeCamera{64, 48, 50.0, 50.0, 31.5, 23.5};
  return c;
}

DepthFrame frame(std::int64_t n) {
  DepthFrame f;
  f.number = n;
  f.timestamp_s = static_cast<double>(n) / 30.0;
  f.depth = depth_image(64, 48);
  return f;
}

TEST(DatasetWriter, RefusesANonEmptyFolderUnlessOverwriting) {
  TempDir dir;
  const std::string out = (dir.path() / "ds").string();
  {
    DatasetWriter w(out, small_camera());
    for (int i = 0; i < 3; ++i) w.write(frame(i));
    EXPECT_EQ(w.frames_written(), 3u);
  }
  write_file(out + "/notes.txt", "keep me");
  EXPECT_EQ(bad_input_reason([&] { DatasetWriter w(out, small_camera()); }, out),
            "exists and is not empty; use --force");
  {
    DatasetWriter w(out, small_camera(), /*overwrite=*/true);
    w.write(frame(7));
  }
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out + "/depth")) names.push_back(e.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"000007.png"});
  EXPECT_EQ(read_file(out + "/notes.txt"), "keep me");
  EXPECT_EQ(read_file(out + "/frames.csv"), "frame,timestamp_s\n7,0.23333333333333334\n");
  EXPECT_FALSE(fs::exists(out + "/labels.jsonl"));
  EXPECT_FALSE(fs::exists(out + "/rgb"));
}

TEST(DatasetWriter, WritesEveryFileAsItGoes) {
  TempDir dir;
  const std::string out = (dir.path() / "ds").string();
  DatasetWriter w(out, small_camera(), false, /*write_poses=*/true);
  EXPECT_EQ(read_camera_yaml(out + "/camera.yaml"), small_camera());
  DepthFrame f = frame(0);
  f.colour = cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  f.world_from_camera = pose(0, 0, 1.2, 0);
  FrameLabel label;
  label.frame = 0;
  label.persons.emplace_back();
  w.write(f, label);
  // Still open, everything of frame 0 is on disk.
  EXPECT_TRUE(fs::exists(out + "/depth/000000.png"));
  EXPECT_TRUE(fs::exists(out + "/rgb/000000.png"));
  EXPECT_EQ(read_file(out + "/labels.jsonl"), format_label_line(label) + "\n");
  const FramesCsv csv = read_frames_csv(out + "/frames.csv");
  EXPECT_TRUE(csv.has_poses);
  ASSERT_EQ(csv.frames.size(), 1u);
  EXPECT_TRUE(csv.frames[0].world_from_camera->isApprox(*f.world_from_camera, 1e-14));
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".part"), std::string::npos) << e.path();
}

TEST(DatasetWriter, RefusesFramesThatBreakTheRules) {
  TempDir dir;
  const std::string out = (dir.path() / "ds").string();
  DatasetWriter w(out, small_camera());
  w.write(frame(5));
  EXPECT_CONTAINS(bad_input_reason([&] { w.write(frame(5)); }, out),
                  "frame 5: frame numbers must increase (the previous frame was 5)");
  DepthFrame small = frame(6);
  small.depth = depth_image(32, 24);
  EXPECT_CONTAINS(bad_input_reason([&] { w.write(small); }, out),
                  "frame 6: depth is 32x24, the camera is 64x48");
  DepthFrame coloured = frame(6);
  coloured.colour = cv::Mat(48, 64, CV_8UC3, cv::Scalar(0));
  EXPECT_CONTAINS(bad_input_reason([&] { w.write(coloured); }, out),
                  "has colour but the first frame had none");
  FrameLabel label;
  label.frame = 9;
  EXPECT_CONTAINS(bad_input_reason([&] { w.write(frame(6), label); }, out),
                  "the label is for frame 9");
  w.write(frame(6));
  EXPECT_EQ(w.frames_written(), 2u);
  EXPECT_EQ(read_frames_csv(out + "/frames.csv").frames.size(), 2u);
}

TEST(DatasetWriter, RefusesColourThatIsNotBgr) {
  TempDir dir;
  const std::string out = (dir.path() / "ds").string();
  DatasetWriter w(out, small_camera());
  DepthFrame f = frame(0);
  f.colour = cv::Mat(48, 64, CV_8UC1, cv::Scalar(0));
  EXPECT_CONTAINS(bad_input_reason([&] { w.write(f); }, out),
                  "frame 0: colour frame must be 8-bit BGR");
  EXPECT_EQ(w.frames_written(), 0u);
  EXPECT_FALSE(fs::exists(out + "/depth/000000.png"));
}

TEST(DatasetWriter, QuantisesFloatMetresWithTheCameraScale) {
  TempDir dir;
  const std::string out = (dir.path() / "ds").string();
  Camera cam = small_camera();
  cam.depth_scale = 0.0005;
  DatasetWriter w(out, cam);
  DepthFrame f = frame(0);
  f.depth = cv::Mat(48, 64, CV_32FC1, cv::Scalar(2.0f));
  f.depth.at<float>(1, 1) = 0.0f;
  w.write(f);
  const cv::Mat back = read_depth_png(out + "/depth/000000.png", &cam.pinhole);
  EXPECT_EQ(back.at<std::uint16_t>(0, 0), 4000);
  EXPECT_EQ(back.at<std::uint16_t>(1, 1), 0);
}

}  // namespace
}  // namespace orient
