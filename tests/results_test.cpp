#include "orient/results.hpp"

#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "orient/error.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::TempDir;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

PersonEstimate full_estimate() {
  PersonEstimate p;
  p.track_id = 3;
  p.target = true;
  p.bbox = Box{100.125, 50.0, 72.3, 96.7};
  p.position_m = Eigen::Vector3d(0.1 + 0.2, 2.345678901234567, 1.05);
  p.orientation_deg = 31.5;
  p.world_position_m = Eigen::Vector3d(10.000000000000002, -3.25, 1.05);
  p.world_yaw_deg = -58.5;
  p.orientation_std_deg = 6.2;
  p.measured_orientation_deg = 1.0 / 3.0;
  p.walking_direction_deg = 180.0;
  p.speed_mps = 0.8;
  return p;
}

TEST(Results, RoundTripKeepsEveryFieldExactly) {
  FrameResult r;
  r.frame = 12;
  r.timestamp_s = 1305031102.160407;  // a TUM timestamp: needs all 16 digits
  r.persons.push_back(full_estimate());
  PersonEstimate& unknown = r.persons.emplace_back();
  unknown.track_id = 4;
  unknown.bbox = Box{1, 2, 3, 4};
  unknown.position_m = Eigen::Vector3d(0.5, 3.0, 1.1);
  const FrameResult back = parse_result_line(format_result_line(r), "run.jsonl", 1);
  EXPECT_EQ(back, r);
  EXPECT_FALSE(back.persons[1].orientation_deg.has_value());
}

TEST(Results, WritesNullForEveryUnknownValue) {
  FrameResult r;
  r.frame = 2;
  r.persons.emplace_back().track_id = 1;
  EXPECT_EQ(format_result_line(r),
            R"({"frame": 2, "timestamp_s": null, "persons": [{"track_id": 1, "target": false, )"
            R"("bbox": [0.0, 0.0, 0.0, 0.0], "position_m": [0.0, 0.0, 0.0], )"
            R"("orientation_deg": null, "world_position_m": null, "world_yaw_deg": null, )"
            R"("orientation_std_deg": null, "measured_orientation_deg": null, )"
            R"("walking_direction_deg": null, "speed_mps": null}]})");
}

TEST(Results, ParsesTheContractExample) {
  const FrameResult r = parse_result_line(
      R"({"frame": 12, "timestamp_s": 0.4, "persons": [{"track_id": 1, "target": true, )"
      R"("bbox": [10, 20, 30, 40], "position_m": [0.1, 2.0, 1.0], "orientation_deg": 31.5, )"
      R"("world_position_m": null, "world_yaw_deg": null, "orientation_std_deg": 6.2, )"
      R"("measured_orientation_deg": 28.0, "walking_direction_deg": null, "speed_mps": 0.8, )"
      R"("extra": "ignored"}]})",
      "run.jsonl", 1);
  EXPECT_EQ(r.frame, 12);
  EXPECT_EQ(r.timestamp_s, 0.4);
  ASSERT_EQ(r.persons.size(), 1u);
  EXPECT_TRUE(r.persons[0].target);
  EXPECT_EQ(r.persons[0].orientation_deg, 31.5);
  EXPECT_FALSE(r.persons[0].world_yaw_deg.has_value());
  EXPECT_EQ(r.persons[0].measured_orientation_deg, 28.0);
  EXPECT_EQ(r.persons[0].speed_mps, 0.8);
}

TEST(Results, ParseErrorsNameTheLineAndField) {
  const auto reason_of = [](const std::string& line) {
    try {
      parse_result_line(line, "run.jsonl", 4);
    } catch (const BadInput& e) {
      EXPECT_EQ(e.file(), "run.jsonl");
      return e.reason();
    }
    return std::string("accepted");
  };
  const std::string person = R"("track_id": 1, "target": true, "bbox": [1, 2, 3, 4], )"
                             R"("position_m": [0, 1, 1])";
  EXPECT_EQ(reason_of("{"), "line 4: not valid JSON");
  EXPECT_EQ(reason_of(R"({"frame": 1, "persons": [{"target": true}]})"),
            "line 4: persons[0].track_id: missing");
  EXPECT_EQ(reason_of(R"({"frame": 1, "persons": [{"track_id": 1, "target": 1}]})"),
            "line 4: persons[0].target: expected true or false, got 1");
  EXPECT_NE(
      reason_of(R"({"frame": 1, "persons": [{)" + person + R"(, "orientation_deg": "left"}]})")
          .find("persons[0].orientation_deg: expected a number"),
      std::string::npos);
  EXPECT_NE(reason_of(R"({"frame": 1, "persons": [{)" + person + R"(, "speed_mps": -1}]})")
                .find("persons[0].speed_mps: must be >= 0"),
            std::string::npos);
  EXPECT_NE(reason_of(R"({"frame": 1, "timestamp_s": "now", "persons": []})").find("timestamp_s"),
            std::string::npos);
  EXPECT_EQ(reason_of(R"({"frame": 1, "persons": [{)" + person + "}]}"), "accepted");
}

TEST(Results, FormatRefusesNaNAndOutOfRangeAngles) {
  FrameResult r;
  r.frame = 9;
  r.persons.push_back(full_estimate());
  r.persons[0].orientation_deg = std::nan("");
  EXPECT_THROW(format_result_line(r), BadInput);
  r.persons[0].orientation_deg = -180.0;
  EXPECT_THROW(format_result_line(r), BadInput);
  r.persons[0].orientation_deg = 10.0;
  r.persons[0].orientation_std_deg = -1.0;
  EXPECT_THROW(format_result_line(r), BadInput);
  r.persons[0].orientation_std_deg = std::nullopt;
  EXPECT_NO_THROW(format_result_line(r));
}

TEST(ResultWriter, FlushesEachLineAndReadsBack) {
  TempDir dir;
  const std::string path = dir.file("run.jsonl");
  std::vector<FrameResult> written;
  {
    ResultWriter w(path);
    for (int i = 0; i < 3; ++i) {
      FrameResult r;
      r.frame = i * 2;
      r.timestamp_s = i / 30.0;
      if (i == 1) r.persons.push_back(full_estimate());
      w.write(r);
      written.push_back(r);
      // Flushed: the file already holds every line while the writer is alive.
      const std::string text = read_file(path);
      EXPECT_EQ(static_cast<int>(std::count(text.begin(), text.end(), '\n')), i + 1);
    }
    EXPECT_EQ(w.lines_written(), 3u);
    EXPECT_EQ(w.path(), path);
  }
  EXPECT_EQ(read_results(path), written);
}

TEST(ResultWriter, UncreatableFileIsBadInput) {
  TempDir dir;
  const std::string path = dir.file("no/such/folder/run.jsonl");
  try {
    ResultWriter w(path);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.reason().find("cannot create"), std::string::npos);
  }
}

TEST(ResultWriter, ReadResultsReportsTheBadLine) {
  TempDir dir;
  const std::string path = dir.file("run.jsonl");
  std::ofstream(path) << R"({"frame": 0, "timestamp_s": null, "persons": []})"
                      << "\n\nnot json\n";
  try {
    read_results(path);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.reason(), "line 3: not valid JSON");
  }
}

}  // namespace
}  // namespace orient
