// orient-cli run --threads and orient-cli bench: the built binary with the shipped models on a
// small simulated folder with colour (so both PNG kinds are decoded ahead and the face cue runs).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli_run.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;
using test_support::CliRun;
using test_support::read_file;
using test_support::run_cli;
using test_support::TempDir;

constexpr int kFrames = 40;

// walk-diamond with colour (seed 26: the walker is found from about frame 22 on).
fs::path walk_folder(const fs::path& tmp) {
  const fs::path ds = tmp / "walk";
  const CliRun r = run_cli(tmp, {"--quiet", "synth", "--scenario", "walk-diamond", "--frames",
                                 std::to_string(kFrames), "--seed", "26", "--rgb", "--out",
                                 ds.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  return ds;
}

std::string run_jsonl(const fs::path& tmp, const fs::path& ds, int threads) {
  const fs::path out = tmp / ("run-" + std::to_string(threads) + ".jsonl");
  const CliRun r = run_cli(tmp, {"--quiet", "run", ds.string(), "--threads",
                                 std::to_string(threads), "--out", out.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  return read_file(out);
}

TEST(CliBench, DecodingAheadGivesByteIdenticalJsonl) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const std::string one = run_jsonl(tmp.path(), ds, 1);
  ASSERT_EQ(std::count(one.begin(), one.end(), '\n'), kFrames);
  EXPECT_NE(one.find("\"track_id\""), std::string::npos) << "somebody is reported";
  EXPECT_EQ(run_jsonl(tmp.path(), ds, 2), one);
  EXPECT_EQ(run_jsonl(tmp.path(), ds, 4), one);
}

TEST(CliBench, AnUnreadableFrameIsSkippedWithEitherThreadCount) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const fs::path bad = ds / "depth" / "000030.png";
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << "not a png";
  for (const char* threads : {"1", "2"}) {
    const fs::path out = tmp.path() / "run.jsonl";
    const CliRun r =
        run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--threads", threads, "--out",
                             out.string()});
    EXPECT_EQ(r.code, 3) << threads;
    EXPECT_NE(r.err.find(bad.string() + ": not a PNG file; frame skipped"), std::string::npos)
        << r.err;
    const std::string jsonl = read_file(out);
    EXPECT_EQ(std::count(jsonl.begin(), jsonl.end(), '\n'), kFrames - 1)
        << "the frames before and after it";
    EXPECT_NE(jsonl.find("{\"frame\": 31,"), std::string::npos) << jsonl;
  }
}

TEST(CliBench, JsonHasEveryStagesFigures) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const CliRun r = run_cli(tmp.path(), {"--quiet", "bench", ds.string(), "--json", "--repeat", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 2 * kFrames);
  EXPECT_EQ(j["folder_frames"], kFrames);
  EXPECT_TRUE(j["colour"].get<bool>());
  for (const char* key :
       {"pipeline_median_ms", "pipeline_p99_ms", "fps", "peak_rss_mb", "decode_median_ms",
        "detect_median_ms", "orientation_median_ms", "record_median_ms", "rss_early_mb",
        "rss_end_mb", "persons_per_frame", "pipeline_cpu_median_ms", "cpu_fps"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    const double v = j[key].get<double>();
    EXPECT_TRUE(std::isfinite(v) && v > 0.0) << key << " = " << v;
  }
  ASSERT_TRUE(j.contains("track_median_ms"));
  EXPECT_GE(j["track_median_ms"].get<double>(), 0.0);
  EXPECT_GE(j["pipeline_p99_ms"].get<double>(), j["pipeline_median_ms"].get<double>());
  EXPECT_GE(j["pipeline_median_ms"].get<double>(), j["detect_median_ms"].get<double>());
  EXPECT_GE(j["peak_rss_mb"].get<double>(), j["peak_rss_early_mb"].get<double>());
}

TEST(CliBench, OverlayIsRefused) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const CliRun r = run_cli(tmp.path(), {"--quiet", "bench", ds.string(), "--overlay",
                                        (tmp.path() / "o").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--overlay"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace orient
