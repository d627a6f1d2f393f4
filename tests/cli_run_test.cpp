// orient-cli run, eval and demo end to end: the built binary with the shipped models on small
// simulated folders.

#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "orient/results.hpp"
#include "support/cli_run.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;
using test_support::CliRun;
using test_support::read_file;
using test_support::run_cli;
using test_support::TempDir;

// The diamond walk (150 frames: the path's timing scales with the length), cut to `frames`
// frames from frame 25 (with this seed the walker starts 1.1 m away and is found from about
// frame 22 on).
fs::path walk_folder(const fs::path& tmp, int frames) {
  const fs::path ds = tmp / "walk";
  const CliRun r = run_cli(tmp, {"--quiet", "synth", "--scenario", "walk-diamond", "--frames",
                                 "150", "--seed", "26", "--out", ds.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  for (int i = 0; i < 150; ++i) {
    if (i >= 25 && i < 25 + frames) continue;
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", i);
    fs::remove(ds / "depth" / name);
  }
  return ds;
}

TEST(CliRun, WritesEveryPersonsOrientationFrameByFrame) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path(), 12);
  const fs::path out = tmp.path() / "run.jsonl", overlay = tmp.path() / "overlay";
  const fs::path video = tmp.path() / "run.avi";
  const CliRun r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--out", out.string(),
                                        "--overlay", overlay.string(), "--video", video.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<FrameResult> results = read_results(out.string());
  ASSERT_EQ(results.size(), 12u);
  int with_orientation = 0;
  for (const FrameResult& f : results)
    for (const PersonEstimate& p : f.persons) {
      ASSERT_TRUE(p.orientation_deg.has_value()) << "frame " << f.frame;
      EXPECT_GT(*p.orientation_std_deg, 0.0);
      EXPECT_FALSE(p.world_position_m.has_value()) << "no camera poses: world fields are null";
      ++with_orientation;
    }
  EXPECT_GE(with_orientation, 8) << "the walker is reported from the third frame on";
  EXPECT_TRUE(fs::is_regular_file(overlay / "000036.png"));
  EXPECT_GT(fs::file_size(video), 1000u);
}

TEST(CliRun, EvalScoresAndDrawsThePlots) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path(), 30);
  const fs::path plots = tmp.path() / "plots";
  const CliRun r =
      run_cli(tmp.path(), {"--quiet", "eval", ds.string(), "--json", "--plots", plots.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 30);
  EXPECT_GT(j["detection"]["recall"].get<double>(), 0.5);
  EXPECT_GE(j["orientation"]["matched"].get<int>(), 5) << "(near people touch the bottom edge: out of scope)";
  EXPECT_LT(j["orientation"]["maae_deg"].get<double>(), 45.0);
  for (const char* key : {"accuracy_20", "accuracy_45", "class_accuracy", "flip_rate"})
    EXPECT_TRUE(j["orientation"].contains(key)) << key;
  EXPECT_GT(j["fps"].get<double>(), 0.0);
  EXPECT_TRUE(fs::is_regular_file(plots / "confusion.png"));
  EXPECT_TRUE(fs::is_regular_file(plots / "orientation.png"));
}

TEST(CliRun, WithCameraPosesRunAndEvalWorkInTheWorldFrame) {
  TempDir tmp;
  const fs::path ds = tmp.path() / "moving";
  CliRun r = run_cli(tmp.path(), {"--quiet", "synth", "--scenario", "moving-camera", "--frames",
                                  "40", "--seed", "43", "--out", ds.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path out = tmp.path() / "run.jsonl", plain = tmp.path() / "plain.jsonl";
  r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  int persons = 0;
  for (const FrameResult& f : read_results(out.string()))
    for (const PersonEstimate& p : f.persons) {
      ++persons;
      EXPECT_TRUE(p.world_position_m.has_value()) << "frame " << f.frame;
      EXPECT_EQ(p.world_yaw_deg.has_value(), p.orientation_deg.has_value()) << "frame " << f.frame;
    }
  EXPECT_GE(persons, 30);
  r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--out", plain.string(), "--ignore-poses"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const FrameResult& f : read_results(plain.string()))
    for (const PersonEstimate& p : f.persons) EXPECT_FALSE(p.world_position_m.has_value());
  r = run_cli(tmp.path(), {"--quiet", "eval", ds.string(), "--json", "--plots", ""});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["world_position"]["pairs"].get<int>(), 20);
  EXPECT_LT(j["world_position"]["mean_error_m"].get<double>(), 0.1);
  EXPECT_GT(j["world_yaw"]["matched"].get<int>(), 20);
  EXPECT_GT(j["walking_direction"]["truths"].get<int>(), 0);
}

TEST(CliRun, BadModelsAndFoldersAreNamed) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path(), 3);
  // A detector model given as the orientation model: another kind of file.
  const std::string detector = std::string(ORIENT_SOURCE_DIR) + "/models/detector.model";
  CliRun r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--orientation-model", detector});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(detector + ": not an orient orientation model"), std::string::npos) << r.err;
  const fs::path truncated = tmp.path() / "short.model";
  const std::string text =
      read_file(std::string(ORIENT_SOURCE_DIR) + "/models/orientation.model");
  std::ofstream(truncated, std::ios::binary) << text.substr(0, text.size() / 2);
  r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--orientation-model", truncated.string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(truncated.string() + ": truncated"), std::string::npos) << r.err;
  fs::remove(ds / "labels.jsonl");
  r = run_cli(tmp.path(), {"--quiet", "eval", ds.string(), "--plots", ""});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("has no labels.jsonl"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace orient
