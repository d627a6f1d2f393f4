#include "orient/labels.hpp"

#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "orient/error.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::TempDir;

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

PersonLabel full_person() {
  PersonLabel p;
  p.id = 7;
  p.bbox = Box{10.25, 20.5, 0.1 + 0.2, 1.0 / 3.0};
  p.position_m = Eigen::Vector3d(-0.123456789012345, 2.718281828459045, 1e-7);
  p.orientation_deg = 180.0;
  p.walking = true;
  p.world_position_m = Eigen::Vector3d(123456.789, -0.0001, 1.2);
  p.world_yaw_deg = -179.999999;
  for (std::size_t i = 0; i < kJointNames.size(); ++i)
    p.joints[kJointNames[i]] = Eigen::Vector3d(0.01 * static_cast<double>(i), 1.0 / (1.0 + i), 3.3);
  p.gesture = 3;
  return p;
}

TEST(Labels, RoundTripKeepsEveryFieldExactly) {
  FrameLabel label;
  label.frame = 12;
  label.persons.push_back(full_person());
  label.persons.emplace_back().id = 2;  // only the id given
  const std::string line = format_label_line(label);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const FrameLabel back = parse_label_line(line, "labels.jsonl", 1);
  EXPECT_EQ(back, label);
  EXPECT_EQ(back.persons[0].joints.size(), kJointNames.size());
  EXPECT_FALSE(back.persons[1].bbox.has_value());
  EXPECT_FALSE(back.persons[1].walking.has_value());
}

TEST(Labels, EmptyFrameRoundTrips) {
  FrameLabel label;
  label.frame = 0;
  const std::string line = format_label_line(label);
  EXPECT_EQ(line, R"({"frame": 0, "persons": []})");
  EXPECT_EQ(parse_label_line(line, "x", 1), label);
}

TEST(Labels, WritesNullForUnknownValuesInContractOrder) {
  FrameLabel label;
  label.frame = 3;
  PersonLabel& p = label.persons.emplace_back();
  p.id = 1;
  p.orientation_deg = -30.0;
  EXPECT_EQ(format_label_line(label),
            R"({"frame": 3, "persons": [{"id": 1, "bbox": null, "position_m": null, )"
            R"("orientation_deg": -30.0, "walking": null, "world_position_m": null, )"
            R"("world_yaw_deg": null, "joints": null, "gesture": null}]})");
}

TEST(Labels, ReadsRealDataWithExtraFieldsAndIntegers) {
  // As the UC3M sample writes it: integer box, null orientation, extra keys at both levels.
  const std::string line =
      R"({"frame": 2, "persons": [{"id": 4, "bbox": [44, 83, 220, 395], )"
      R"("position_m": [-0.492, 2.204, 0.967], "orientation_deg": 0.0, "approx": true, )"
      R"("truncated": true, "stature_m": 1.52}], "ignore_bboxes": [[424, 136, 170, 342]]})";
  const FrameLabel l = parse_label_line(line, "labels.jsonl", 3);
  EXPECT_EQ(l.frame, 2);
  ASSERT_EQ(l.persons.size(), 1u);
  EXPECT_EQ(l.persons[0].id, 4);
  EXPECT_EQ(*l.persons[0].bbox, (Box{44, 83, 220, 395}));
  EXPECT_DOUBLE_EQ(l.persons[0].position_m->y(), 2.204);
  EXPECT_EQ(l.persons[0].orientation_deg, 0.0);
  EXPECT_TRUE(l.persons[0].joints.empty());
}

TEST(Labels, NullMeansNotGiven) {
  const FrameLabel l = parse_label_line(
      R"({"frame": 1, "persons": [{"id": 1, "bbox": null, "orientation_deg": null, "joints": null}]})",
      "x", 1);
  EXPECT_FALSE(l.persons[0].bbox.has_value());
  EXPECT_FALSE(l.persons[0].orientation_deg.has_value());
  EXPECT_TRUE(l.persons[0].joints.empty());
}

struct BadLine {
  const char* line;
  const char* reason;  ///< expected in BadInput::reason()
};

void PrintTo(const BadLine& b, std::ostream* os) { *os << b.reason; }

class LabelsBadLine : public ::testing::TestWithParam<BadLine> {};

TEST_P(LabelsBadLine, ThrowsBadInputNamingLineAndField) {
  try {
    parse_label_line(GetParam().line, "data/labels.jsonl", 7);
    FAIL() << "accepted: " << GetParam().line;
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), "data/labels.jsonl");
    EXPECT_EQ(e.reason().rfind("line 7: ", 0), 0u) << e.reason();
    EXPECT_NE(e.reason().find(GetParam().reason), std::string::npos) << e.reason();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, LabelsBadLine,
    ::testing::Values(
        BadLine{R"({"frame": 1, "persons": [)", "not valid JSON"},
        BadLine{"frame 1", "not valid JSON"}, BadLine{"[1, 2]", "expected a JSON object"},
        BadLine{R"({"persons": []})", "frame: missing"},
        BadLine{R"({"frame": "12", "persons": []})", "frame: expected an integer"},
        BadLine{R"({"frame": 1.5, "persons": []})", "frame: expected an integer"},
        BadLine{R"({"frame": -1, "persons": []})", "frame: integer -1 is out of range"},
        BadLine{R"({"frame": 1})", "persons: missing"},
        BadLine{R"({"frame": 1, "persons": {}})", "persons: expected an array"},
        BadLine{R"({"frame": 1, "persons": [3]})", "persons[0]: expected an object"},
        BadLine{R"({"frame": 1, "persons": [{"bbox": [1, 2, 3, 4]}]})", "persons[0].id: missing"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "bbox": [1, 2, 3]}]})",
                "persons[0].bbox: expected 4 numbers"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "bbox": [1, 2, "3", 4]}]})",
                "persons[0].bbox: expected 4 numbers"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "bbox": [1, 2, 0, 4]}]})",
                "persons[0].bbox: width and height must be positive"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1}, {"id": 2, "position_m": [1, 2]}]})",
                "persons[1].position_m: expected 3 numbers"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "orientation_deg": "left"}]})",
                "persons[0].orientation_deg: expected a number, got string \"left\""},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "orientation_deg": 180.5}]})",
                "outside (-180, 180]"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "orientation_deg": -180}]})",
                "outside (-180, 180]"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "world_yaw_deg": 270}]})",
                "persons[0].world_yaw_deg"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "walking": "yes"}]})",
                "persons[0].walking: expected true or false"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "joints": [1, 2, 3]}]})",
                "persons[0].joints: expected an object"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "joints": {"head": [1, 2]}}]})",
                "persons[0].joints.head: expected 3 numbers"},
        BadLine{R"({"frame": 1, "persons": [{"id": 1, "gesture": 1.5}]})",
                "persons[0].gesture: expected an integer"},
        BadLine{R"({"frame": 1, "persons": [{"id": true}]})",
                "persons[0].id: expected an integer"}));

TEST(Labels, AcceptsOrientationOf180) {
  const FrameLabel l =
      parse_label_line(R"({"frame": 1, "persons": [{"id": 1, "orientation_deg": 180}]})", "x", 1);
  EXPECT_EQ(l.persons[0].orientation_deg, 180.0);
}

TEST(Labels, FormatRefusesValuesTheFormatCannotHold) {
  FrameLabel label;
  label.frame = 5;
  label.persons.emplace_back().orientation_deg = 190.0;
  EXPECT_THROW(format_label_line(label), BadInput);
  label.persons[0].orientation_deg = 10.0;
  label.persons[0].position_m = Eigen::Vector3d(0.0, std::nan(""), 1.0);
  try {
    format_label_line(label);
    FAIL() << "NaN written";
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), "frame 5");
    EXPECT_NE(e.reason().find("position_m"), std::string::npos);
  }
}

TEST(Labels, ReadLabelsSkipsBlankLinesAndCountsLinesForErrors) {
  TempDir dir;
  const std::string path = dir.file("labels.jsonl");
  write_file(
      path,
      "{\"frame\": 3, \"persons\": []}\r\n\n   \n{\"frame\": 1, \"persons\": [{\"id\": 2}]}\n");
  const auto labels = read_labels(path);
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels.begin()->first, 1);
  EXPECT_EQ(labels.at(1).persons.at(0).id, 2);
  EXPECT_TRUE(labels.at(3).persons.empty());

  write_file(path,
             "{\"frame\": 3, \"persons\": []}\n\n{\"frame\": 4, \"persons\": [{\"id\": 1, "
             "\"orientation_deg\": \"left\"}]}\n");
  try {
    read_labels(path);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.reason().rfind("line 3: persons[0].orientation_deg", 0), 0u) << e.reason();
  }
}

TEST(Labels, ReadLabelsRejectsAFrameLabelledTwice) {
  TempDir dir;
  const std::string path = dir.file("labels.jsonl");
  write_file(path, "{\"frame\": 3, \"persons\": []}\n{\"frame\": 3, \"persons\": []}\n");
  try {
    read_labels(path);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_NE(e.reason().find("line 2: frame 3 is already labelled on line 1"), std::string::npos)
        << e.reason();
  }
}

TEST(Labels, ReadLabelsOfAMissingFileNamesIt) {
  TempDir dir;
  try {
    read_labels(dir.file("nope.jsonl"));
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), dir.file("nope.jsonl"));
  }
}

}  // namespace
}  // namespace orient
