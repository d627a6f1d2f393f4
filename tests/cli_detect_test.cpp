// orient-cli train-detector, detect and eval-detect end to end (the built binary on a tiny
// simulated folder and the shipped model).

#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/temp_dir.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "orient/results.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::CliRun;
using orient::test_support::read_file;
using orient::test_support::run_cli;
using orient::test_support::TempDir;

const std::string kShippedModel = std::string(ORIENT_SOURCE_DIR) + "/models/detector.model";

/// A small simulated folder: one person standing, 5 frames.
fs::path tiny_folder(const fs::path& tmp) {
  const fs::path ds = tmp / "static";
  const CliRun r = run_cli(tmp, {"--quiet", "synth", "--scenario", "static", "--frames", "5",
                                 "--seed", "901", "--out", ds.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  return ds;
}

TEST(CliDetect, WritesOneValidLinePerFrame) {
  TempDir tmp;
  const fs::path ds = tiny_folder(tmp.path());
  const fs::path out = tmp.path() / "run.jsonl";
  const fs::path overlay = tmp.path() / "overlay";
  const CliRun r = run_cli(tmp.path(), {"--quiet", "detect", ds.string(), "--model", kShippedModel,
                                        "--out", out.string(), "--overlay", overlay.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<FrameResult> results = read_results(out.string());
  ASSERT_EQ(results.size(), 5u);
  for (std::size_t k = 0; k < results.size(); ++k) {
    EXPECT_EQ(results[k].frame, static_cast<std::int64_t>(k));
    for (const PersonEstimate& p : results[k].persons) {
      EXPECT_GT(p.track_id, 0);
      EXPECT_FALSE(p.orientation_deg.has_value());  // no orientation stage yet: null
    }
  }
  // The person is tracked once the tracker has confirmed them (3 hits).
  EXPECT_EQ(results.back().persons.size(), 1u);
  EXPECT_TRUE(fs::exists(overlay / "000004.png"));
  // Every line is a JSON object with the run output's keys.
  std::istringstream lines(read_file(out));
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_TRUE(j.contains("frame") && j.contains("timestamp_s") && j.contains("persons"));
  }
}

TEST(CliTrainDetector, TrainsTheLinearStageThenFitsOnlyAVerifier) {
  TempDir tmp;
  const fs::path ds = tiny_folder(tmp.path());
  const fs::path linear = tmp.path() / "linear.model", verified = tmp.path() / "verified.model";
  const CliRun a = run_cli(tmp.path(), {"--quiet", "train-detector", ds.string(), "--rounds", "0",
                                        "--no-verifier", "--out", linear.string()});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("support vectors:"), std::string::npos);
  EXPECT_EQ(a.out.find("verifier:"), std::string::npos);
  EXPECT_EQ(read_file(linear).find("\nverifier "), std::string::npos);

  const CliRun b = run_cli(tmp.path(), {"--quiet", "train-detector", ds.string(), "--verifier-only",
                                        linear.string(), "--out", verified.string()});
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("verifier:"), std::string::npos);
  EXPECT_EQ(b.out.find("support vectors:   "), std::string::npos);  // the SVM is kept, not trained
  EXPECT_TRUE(fs::exists(verified));

  const CliRun c = run_cli(tmp.path(), {"train-detector", ds.string(), "--verifier-only",
                                        linear.string(), "--no-verifier", "--out", "x.model"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("--verifier-only"), std::string::npos);
}

TEST(CliDetect, CorruptModelIsBadInput) {
  TempDir tmp;
  const fs::path ds = tiny_folder(tmp.path());
  std::string text = read_file(kShippedModel);
  ASSERT_GT(text.size(), 100u);
  text[text.size() - 10] = text[text.size() - 10] == '1' ? '2' : '1';
  const fs::path bad = tmp.path() / "bad.model";
  std::ofstream(bad, std::ios::binary) << text;
  const CliRun r =
      run_cli(tmp.path(), {"detect", ds.string(), "--model", bad.string(), "--out", "-"});
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err.rfind("orient-cli: error: " + bad.string() + ": ", 0), 0u) << r.err;
  const CliRun missing =
      run_cli(tmp.path(), {"detect", ds.string(), "--model", (tmp.path() / "none.model").string()});
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("none.model"), std::string::npos) << missing.err;
}

TEST(CliEvalDetect, JsonFields) {
  TempDir tmp;
  const fs::path ds = tiny_folder(tmp.path());
  const CliRun r = run_cli(
      tmp.path(), {"--quiet", "eval-detect", ds.string(), "--json", "--model", kShippedModel});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 5);
  EXPECT_EQ(j["labelled_frames"], 5);
  for (const char* part : {"detector", "tracker"})
    for (const char* key : {"recall", "precision", "false_positives_per_100_frames",
                            "mean_position_error_m", "id_switches"})
      EXPECT_TRUE(j[part].contains(key)) << part << "." << key;
  EXPECT_TRUE(j["detector"].contains("average_precision"));
  EXPECT_GE(j["detector"]["recall"].get<double>(), 0.8);
  EXPECT_GT(j["ms_per_frame"]["total"].get<double>(), 0.0);
}

}  // namespace
}  // namespace orient
