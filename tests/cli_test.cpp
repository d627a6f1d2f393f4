// orient-cli end to end (the built binary on datasets made here) and cli_common's parts.

#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/temp_dir.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "orient/dataset.hpp"
#include "orient/error.hpp"
#include "orient/labels.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::CliRun;
using orient::test_support::read_file;
using orient::test_support::run_cli;
using orient::test_support::TempDir;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

constexpr int kW = 64, kH = 48;

Camera small_camera() {
  Camera c;
  c.pinhole = PinholeCamera{kW, kH, 50.0, 51.0, 31.5, 23.5};
  c.ground = GroundFrame{1.25, 5.0};
  c.height_given = true;
  return c;
}

/// A valid dataset: frames 0, 1, 2 and 5, depth 1.000..1.5 m, frames 0 and 2 labelled.
fs::path good_dataset(const fs::path& root) {
  const fs::path ds = root / "ds";
  DatasetWriter w(ds.string(), small_camera());
  for (const std::int64_t n : {0, 1, 2, 5}) {
    DepthFrame f;
    f.number = n;
    f.timestamp_s = 0.1 * static_cast<double>(n);
    f.depth = cv::Mat(kH, kW, CV_16UC1, cv::Scalar(1000 + 100 * static_cast<double>(n)));
    f.depth(cv::Rect(0, 0, kW, kH / 4)).setTo(0);  // a quarter without readings
    if (n == 0 || n == 2) {
      FrameLabel l;
      l.frame = n;
      for (int id = 1; id <= (n == 0 ? 1 : 2); ++id) {
        PersonLabel& p = l.persons.emplace_back();
        p.id = id;
        p.bbox = Box{10, 5, 20, 30};
        p.position_m = Eigen::Vector3d(0.1 * id, 2.0, 1.0);
        p.orientation_deg = id == 1 ? -90.0 : 150.0;
      }
      w.write(f, l);
    } else {
      w.write(f);
    }
  }
  return ds;
}

void expect_one_error_line(const CliRun& r, const std::string& file, const std::string& reason) {
  EXPECT_EQ(r.code, 3) << r.err;
  const std::vector<std::string> lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("orient-cli: error: " + file + ": ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(reason), std::string::npos) << lines[0];
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// ---- end to end -------------------------------------------------------------------------------

TEST(CliInfo, SummarisesAGoodDataset) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  const CliRun r = run_cli(tmp.path(), {"info", ds.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // a short run draws no progress
  for (const char* part :
       {"(dataset folder)", "frames:           4 (numbers 0..5, 2 missing: 3-4)",
        "size:             64x48", "depth scale:      0.001 m per unit",
        "min 1.000 m, median 1.100 m, max 1.500 m; 75.0 % of pixels valid",
        "fx 50 fy 51 cx 31.5 cy 23.5", "height 1.25 m (camera.yaml), pitch 5 deg",
        "0.000 .. 0.500 s (frames.csv)", "colour:           no", "poses:            no",
        "labelled frames:  2 of 4 (2 without labels)",
        "labelled persons: 3 (2 ids; 1..2 per labelled frame, mean 1.50)",
        "orientation:      -90 .. 150 deg (3 of 3 persons have one)"})
    EXPECT_NE(r.out.find(part), std::string::npos) << "missing '" << part << "' in:\n" << r.out;
}

TEST(CliInfo, JsonSummary) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  const CliRun r = run_cli(tmp.path(), {"--quiet", "info", ds.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "dataset folder");
  EXPECT_EQ(j["frames"]["count"], 4);
  EXPECT_EQ(j["frames"]["missing"], 2);
  EXPECT_EQ(j["frames"]["gaps"], nlohmann::json::parse("[[3, 4]]"));
  EXPECT_EQ(j["width"], kW);
  EXPECT_DOUBLE_EQ(j["depth_m"]["median"].get<double>(), 1.1);
  EXPECT_DOUBLE_EQ(j["depth_m"]["valid_fraction"].get<double>(), 0.75);
  EXPECT_EQ(j["camera"]["fy"], 51.0);
  EXPECT_EQ(j["colour"], false);
  EXPECT_EQ(j["labels"]["persons"], 3);
  EXPECT_EQ(j["labels"]["frames_without_labels"], 2);
  EXPECT_EQ(j["labels"]["orientation_deg"]["max"], 150.0);
}

TEST(CliInfo, MissingFolder) {
  TempDir tmp;
  const std::string missing = (tmp.path() / "nowhere").string();
  expect_one_error_line(run_cli(tmp.path(), {"info", missing}), missing, "no such folder");
}

TEST(CliInfo, EightBitDepthPng) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  const fs::path png = ds / "depth" / "000002.png";
  cv::imwrite(png.string(), cv::Mat(kH, kW, CV_8UC1, cv::Scalar(7)));
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), png.string(),
                        "8-bit greyscale PNG, expected 16-bit single-channel depth");
}

TEST(CliInfo, RgbDepthPng) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  const fs::path png = ds / "depth" / "000001.png";
  cv::imwrite(png.string(), cv::Mat(kH, kW, CV_8UC3, cv::Scalar(7, 8, 9)));
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), png.string(),
                        "8-bit RGB PNG, expected 16-bit single-channel depth");
}

TEST(CliInfo, TruncatedDepthPng) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  const fs::path png = ds / "depth" / "000005.png";
  const std::string bytes = read_file(png);
  write_file(png, bytes.substr(0, bytes.size() / 2));
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), png.string(), "truncated PNG");
}

TEST(CliInfo, CameraYamlWithoutCameraMatrix) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  write_file(ds / "camera.yaml", "%YAML:1.0\nimage_width: 64\nimage_height: 48\n");
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), (ds / "camera.yaml").string(),
                        "no camera_matrix");
}

TEST(CliInfo, CameraYamlWithZeroFocalLength) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  write_file(
      ds / "camera.yaml",
      "%YAML:1.0\nimage_width: 64\nimage_height: 48\ncamera_matrix: !!opencv-matrix\n"
      "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 0., 0., 31.5, 0., 51., 23.5, 0., 0., 1. ]\n");
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), (ds / "camera.yaml").string(),
                        "fx = 0 is not a positive focal length");
}

TEST(CliInfo, LabelsLineThatIsNotJson) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  std::ofstream(ds / "labels.jsonl", std::ios::app) << "{\"frame\": 5, \"persons\": [\n";
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), (ds / "labels.jsonl").string(),
                        "line 3: not valid JSON");
}

TEST(CliInfo, LabelsLineWithAWrongType) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  std::ofstream(ds / "labels.jsonl", std::ios::app)
      << R"({"frame": 5, "persons": [{"id": 1, "orientation_deg": "left"}]})"
      << "\n";
  expect_one_error_line(
      run_cli(tmp.path(), {"info", ds.string()}), (ds / "labels.jsonl").string(),
      "line 3: persons[0].orientation_deg: expected a number, got string \"left\"");
}

TEST(CliInfo, EmptyDepthFolder) {
  TempDir tmp;
  const fs::path ds = good_dataset(tmp.path());
  for (const auto& e : fs::directory_iterator(ds / "depth")) fs::remove(e.path());
  expect_one_error_line(run_cli(tmp.path(), {"info", ds.string()}), (ds / "depth").string(),
                        "no depth frames");
}

TEST(CliUsage, UnknownOptionIsExitTwo) {
  TempDir tmp;
  const CliRun r = run_cli(tmp.path(), {"info", "--no-such-option", "x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("orient-cli: usage error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
  EXPECT_EQ(run_cli(tmp.path(), {}).code, 2);                   // no command
  EXPECT_EQ(run_cli(tmp.path(), {"info"}).code, 2);             // no DIR
  EXPECT_EQ(run_cli(tmp.path(), {"no-such-command"}).code, 2);  // unknown command
}

TEST(CliUsage, HelpAndVersionAreExitZero) {
  TempDir tmp;
  const CliRun help = run_cli(tmp.path(), {"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("info"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--quiet"), std::string::npos) << help.out;
  const CliRun info_help = run_cli(tmp.path(), {"info", "--help"});
  EXPECT_EQ(info_help.code, 0);
  EXPECT_NE(info_help.out.find("--json"), std::string::npos) << info_help.out;
  const CliRun version = run_cli(tmp.path(), {"--version"});
  EXPECT_EQ(version.code, 0);
  EXPECT_EQ(version.out.rfind("orient-cli ", 0), 0u) << version.out;
}

// ---- cli_common -------------------------------------------------------------------------------

/// Runs cli::run on an app whose one command throws `e`.
template <typename E>
std::pair<int, std::string> run_throwing(const E& e) {
  CLI::App app{"test", "orient-cli"};
  cli::GlobalOptions g;
  cli::add_global_options(app, g);
  app.add_subcommand("boom", "throws")->callback([&] { throw e; });
  std::ostringstream out, err;
  const char* argv[] = {"orient-cli", "boom"};
  const int code = cli::run(app, 2, argv, out, err);
  return {code, err.str()};
}

TEST(CliCommon, MapsExceptionsToExitCodesAndOneLine) {
  EXPECT_EQ(run_throwing(BadInput("a/b.png", "8-bit PNG")),
            std::make_pair(3, std::string("orient-cli: error: a/b.png: 8-bit PNG\n")));
  EXPECT_EQ(run_throwing(InvalidParams("--fps must be positive")),
            std::make_pair(2, std::string("orient-cli: error: --fps must be positive\n")));
  EXPECT_EQ(run_throwing(std::runtime_error("two\nlines")),
            std::make_pair(1, std::string("orient-cli: internal error: two lines\n")));
  EXPECT_EQ(run_throwing(CLI::ValidationError("--x", "bad")).first, 2);
}

TEST(CliCommon, QuietOptionIsSeenByCommands) {
  CLI::App app{"test", "orient-cli"};
  cli::GlobalOptions g;
  cli::add_global_options(app, g);
  bool quiet_seen = false;
  app.add_subcommand("cmd", "")->callback([&] { quiet_seen = g.quiet; });
  std::ostringstream out, err;
  const char* argv[] = {"orient-cli", "cmd", "--quiet"};  // after the command, too
  EXPECT_EQ(cli::run(app, 3, argv, out, err), 0) << err.str();
  EXPECT_TRUE(quiet_seen);
}

TEST(CliCommon, OneLine) { EXPECT_EQ(cli::one_line("a\nb\r\nc \n"), "a b  c"); }

cli::ProgressOptions test_progress(std::ostream& out, bool tty) {
  cli::ProgressOptions o;
  o.out = &out;
  o.tty = tty;
  o.delay_s = 0.0;
  return o;
}

TEST(Progress, PrintsALineAtEachTenPercentWhenNotATerminal) {
  std::ostringstream out;
  {
    cli::Progress p("info", 20, test_progress(out, false));
    for (int i = 0; i < 20; ++i) p.tick();
    p.finish();
  }
  std::vector<std::string> lines;
  std::istringstream in(out.str());
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 10u) << out.str();
  EXPECT_EQ(lines[0].rfind("info: 10% (2/20 frames, ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("frames/s, ETA "), std::string::npos) << lines[0];
  EXPECT_EQ(lines[9].rfind("info: 100% (20/20 frames", 0), 0u) << lines[9];
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

TEST(Progress, RedrawsOneLineOnATerminal) {
  std::ostringstream out;
  {
    cli::Progress p("synth", 3, test_progress(out, true));
    p.update(1);
    p.update(3);
    p.finish();
  }
  const std::string s = out.str();
  EXPECT_EQ(s.front(), '\r');
  EXPECT_EQ(s.back(), '\n');
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1);
  EXPECT_NE(s.find("synth: [########################] 100% 3/3 frames"), std::string::npos) << s;
}

TEST(Progress, SilentWhenQuietOrQuick) {
  std::ostringstream out;
  cli::ProgressOptions quiet = test_progress(out, false);
  quiet.quiet = true;
  {
    cli::Progress p("info", 5, quiet);
    for (int i = 0; i < 5; ++i) p.tick();
  }
  cli::ProgressOptions slow_start = test_progress(out, true);
  slow_start.delay_s = 60.0;
  {
    cli::Progress p("info", 5, slow_start);
    for (int i = 0; i < 5; ++i) p.tick();
  }
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, AnAbandonedBarEndsItsLine) {
  std::ostringstream out;
  {
    cli::Progress p("info", 10, test_progress(out, true));
    p.update(4);  // an error interrupts the work here
  }
  EXPECT_EQ(out.str().back(), '\n');
}

}  // namespace
}  // namespace orient
