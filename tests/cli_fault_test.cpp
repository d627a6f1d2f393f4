// Faults during orient-cli run and detect, through the built binary: frames that vanish or are
// damaged after the folder was listed, outputs that cannot be written (a missing folder,
// /dev/full, a file size limit hit mid-run), SIGINT and SIGTERM, truncated models. Every output
// left behind is read back with read_results: it must be valid JSONL. Also the determinism of
// the pipeline itself: two instances on the same frames agree exactly.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "orient/pipeline.hpp"
#include "orient/results.hpp"
#include "support/cli_run.hpp"
#include "support/diamond_walk.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;
using test_support::CliRun;
using test_support::read_file;
using test_support::run_cli;
using test_support::TempDir;

constexpr int kFrames = 40;
const std::string kModels = std::string(ORIENT_SOURCE_DIR) + "/models/";

// walk-diamond (seed 26: the walker is found from about frame 22 on), depth only.
fs::path walk_folder(const fs::path& tmp) {
  const fs::path ds = tmp / "walk";
  const CliRun r = run_cli(tmp, {"--quiet", "synth", "--scenario", "walk-diamond", "--frames",
                                 std::to_string(kFrames), "--seed", "26", "--out", ds.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  return ds;
}

std::size_t lines_in(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// orient-cli started with fork + exec, stdout and stderr to files in `tmp`; `in_child` runs in
// the child before the exec (e.g. signal dispositions). wait() returns the exit code (-1 when
// killed by a signal).
class Child {
 public:
  Child(const fs::path& tmp, const std::vector<std::string>& args,
        const std::function<void()>& in_child = [] {})
      : err_(tmp / "child-stderr.txt") {
    const std::string out = (tmp / "child-stdout.txt").string(), err = err_.string();
    std::vector<std::string> argv{ORIENT_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c_argv;
    for (std::string& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      in_child();
      if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
      execv(c_argv[0], c_argv.data());
      _exit(127);
    }
  }
  pid_t pid() const { return pid_; }
  bool running() const {
    siginfo_t info{};
    return waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
           info.si_pid == 0;
  }
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string err() const { return read_file(err_); }

 private:
  fs::path err_;
  pid_t pid_ = -1;
};

TEST(CliFault, UnreadableFramesAreSkippedAndNamedWithAnyThreadCount) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  // Frame 10 vanishes after the folder is listed (a link to nothing lists like a file and
  // reads like a deleted one); frame 30 is cut in half.
  const fs::path gone = ds / "depth" / "000010.png", cut = ds / "depth" / "000030.png";
  fs::remove(gone);
  fs::create_symlink(tmp.path() / "deleted.png", gone);
  const std::string png = read_file(cut);
  std::ofstream(cut, std::ios::binary | std::ios::trunc) << png.substr(0, png.size() / 2);
  std::string first;
  for (const char* threads : {"1", "2", "3"}) {
    const fs::path out = tmp.path() / (std::string("run-") + threads + ".jsonl");
    const CliRun r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--threads", threads,
                                          "--out", out.string()});
    EXPECT_EQ(r.code, 3) << threads;
    const std::vector<std::string> lines = r.err_lines();
    ASSERT_EQ(lines.size(), 3u) << r.err;
    EXPECT_EQ(lines[0].rfind("orient-cli: warning: " + gone.string() + ": ", 0), 0u) << r.err;
    EXPECT_EQ(lines[1].rfind("orient-cli: warning: " + cut.string() + ": truncated PNG", 0), 0u)
        << r.err;
    for (int i : {0, 1})
      EXPECT_NE(lines[i].find("; frame skipped"), std::string::npos) << lines[i];
    EXPECT_NE(lines[2].find("orient-cli: error: "), std::string::npos);
    EXPECT_NE(lines[2].find("2 of 40 frames could not be read and were skipped"),
              std::string::npos)
        << lines[2];
    const std::vector<FrameResult> results = read_results(out.string());
    ASSERT_EQ(results.size(), static_cast<std::size_t>(kFrames - 2)) << "every good frame";
    EXPECT_EQ(results[9].frame, 9);
    EXPECT_EQ(results[10].frame, 11);
    EXPECT_EQ(results.back().frame, kFrames - 1) << "the frames after the bad ones are there";
    const std::string jsonl = read_file(out);
    if (first.empty()) first = jsonl;
    EXPECT_EQ(jsonl, first) << "--threads " << threads << " gives the same output";
  }
  EXPECT_NE(first.find("\"track_id\""), std::string::npos) << "somebody is reported";
}

TEST(CliFault, DetectSkipsAnUnreadableFrameToo) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const fs::path bad = ds / "depth" / "000005.png";
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << "not a png";
  const fs::path out = tmp.path() / "detect.jsonl";
  const CliRun r = run_cli(tmp.path(), {"--quiet", "detect", ds.string(), "--threads", "2",
                                        "--out", out.string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(bad.string() + ": not a PNG file; frame skipped"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("1 of 40 frames could not be read"), std::string::npos) << r.err;
  EXPECT_EQ(read_results(out.string()).size(), static_cast<std::size_t>(kFrames - 1));
}

TEST(CliFault, AnOutputThatCannotBeCreatedOrWrittenIsNamed) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const std::string missing = (tmp.path() / "no" / "such" / "run.jsonl").string();
  CliRun r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--out", missing});
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err, "orient-cli: error: " + missing +
                       ": cannot create file: No such file or directory\n");
  // /dev/full takes the open and fails every write: the run stops at the first frame.
  r = run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--threads", "2", "--out", "/dev/full"});
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err,
            "orient-cli: error: /dev/full: write failed after 0 lines: No space left on device\n");
}

// Waits until `file` has `lines` lines or the child has ended.
void wait_for_lines(const Child& child, const fs::path& file, std::size_t lines) {
  while (lines_in(read_file(file)) < lines && child.running())
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

TEST(CliFault, AFullDiskMidRunLeavesOnlyCompleteLines) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const fs::path out = tmp.path() / "run.jsonl";
  // Once the first line is out (the models, which go through temporary files, are loaded), the
  // child's file size limit is set to 1001 bytes beyond the output's size: a later write fails
  // with EFBIG as on a full disk, most likely within a line (SIGXFSZ is ignored). Blind
  // multi-scale search makes each frame slow, so the limit is set long before it is reached.
  Child child(tmp.path(), {"--quiet", "run", ds.string(), "--search", "multiscale", "--out",
                           out.string()},
              [] { signal(SIGXFSZ, SIG_IGN); });
  wait_for_lines(child, out, 1);
  const rlim_t limit = fs::file_size(out) + 1001;
  const rlimit fsize{limit, limit};
  ASSERT_EQ(prlimit(child.pid(), RLIMIT_FSIZE, &fsize, nullptr), 0);
  EXPECT_EQ(child.wait(), 3);
  const std::string err = child.err();
  EXPECT_EQ(err.rfind("orient-cli: error: " + out.string() + ": write failed after ", 0), 0u)
      << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  const std::string jsonl = read_file(out);
  EXPECT_LE(jsonl.size(), limit) << "cut back to the last complete line";
  ASSERT_FALSE(jsonl.empty());
  EXPECT_EQ(jsonl.back(), '\n');
  const std::vector<FrameResult> results = read_results(out.string());
  EXPECT_EQ(results.size(), lines_in(jsonl));
  EXPECT_LT(results.size(), static_cast<std::size_t>(kFrames)) << "the run stopped";
  EXPECT_NE(err.find("after " + std::to_string(results.size()) + " lines"), std::string::npos)
      << err;
}

// SIGINT or SIGTERM once the run has written `after` lines: the run finishes its frame, says
// how many frames it wrote and exits 130, its output complete. Blind multi-scale search makes
// each frame slow enough to be caught in the middle of the folder.
void expect_clean_interruption(int signal_number, const char* threads) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const fs::path out = tmp.path() / "run.jsonl";
  Child child(tmp.path(), {"--quiet", "run", ds.string(), "--search", "multiscale", "--threads",
                           threads, "--out", out.string()});
  wait_for_lines(child, out, 2);
  kill(child.pid(), signal_number);
  EXPECT_EQ(child.wait(), 130);
  const std::vector<FrameResult> results = read_results(out.string());
  EXPECT_GE(results.size(), 2u);
  EXPECT_LT(results.size(), static_cast<std::size_t>(kFrames)) << "stopped before the end";
  EXPECT_EQ(child.err(),
            "orient-cli: interrupted after " + std::to_string(results.size()) + " frames\n");
  EXPECT_EQ(read_file(out).back(), '\n');
  for (std::size_t i = 0; i < results.size(); ++i)
    EXPECT_EQ(results[i].frame, static_cast<std::int64_t>(i)) << "in order, none missing";
}

TEST(CliFault, SigintEndsTheRunBetweenFrames) { expect_clean_interruption(SIGINT, "2"); }

TEST(CliFault, SigtermEndsTheRunBetweenFrames) { expect_clean_interruption(SIGTERM, "1"); }

TEST(CliFault, ATruncatedDetectorModelIsNamed) {
  TempDir tmp;
  const fs::path ds = walk_folder(tmp.path());
  const fs::path model = tmp.path() / "short.model";
  const std::string text = read_file(kModels + "detector.model");
  std::ofstream(model, std::ios::binary) << text.substr(0, text.size() / 2);
  const fs::path out = tmp.path() / "run.jsonl";
  const CliRun r =
      run_cli(tmp.path(), {"--quiet", "run", ds.string(), "--model", model.string(), "--out",
                           out.string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err.rfind("orient-cli: error: " + model.string() + ": truncated", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing is written before the models are loaded";
}

// Determinism below the CLI: two pipelines built from the same models give exactly equal
// results on the same frames (no hidden state shared between instances, no randomness).
TEST(Determinism, TwoPipelinesGiveEqualResults) {
  const auto scenario = test_support::diamond_walk(60);
  const auto make = [&] {
    return Pipeline::create({}, scenario->camera(),
                            DetectorModel::load(kModels + "detector.model"),
                            load_orientation_model(kModels + "orientation.model"));
  };
  const auto a = make(), b = make();
  int persons = 0;
  for (int i = 20; i < 60; ++i) {
    const DepthFrame frame = scenario->render(i).frame;
    const FrameResult ra = a->process(frame).result;
    ASSERT_EQ(ra, b->process(frame).result) << "frame " << i;
    persons += static_cast<int>(ra.persons.size());
  }
  EXPECT_GE(persons, 20) << "the walker is tracked, so the comparison covers every field";
}

}  // namespace
}  // namespace orient
