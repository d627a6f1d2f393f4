#pragma once
// What every orient-cli command shares: the global options, the mapping of failures to exit
// codes and one-line messages, and the progress display for multi-frame work.

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace orient::cli {

/// Options given before (or after) the command name; commands read them when they run.
struct GlobalOptions {
  bool quiet = false;  ///< no progress display (errors are still printed)
};

/// orient-cli's exit codes.
enum ExitCode : int {
  kExitOk = 0,        ///< success, also --help and --version
  kExitInternal = 1,  ///< an unexpected failure (a bug or the environment, e.g. out of memory)
  kExitUsage = 2,     ///< bad command line: CLI11 parse errors, orient::InvalidParams
  kExitBadInput = 3,  ///< orient::BadInput: a missing, corrupt or wrong input file
};

/// Adds --quiet and --version to the top-level app, and requires exactly one command.
void add_global_options(CLI::App& app, GlobalOptions& g);

/// Parses the command line (which runs the selected command's callback) and maps the outcome to
/// an ExitCode. Help and version text go to `out`. A failure prints exactly one line to `err`:
/// BadInput as "orient-cli: error: <file>: <reason>", InvalidParams as
/// "orient-cli: error: <what>", anything else as "orient-cli: internal error: <what>"; a CLI11
/// parse error prints CLI11's message and a --help hint.
int run(CLI::App& app, int argc, const char* const* argv, std::ostream& out, std::ostream& err);

/// `text` on one line: newlines and carriage returns become spaces, trailing space is dropped.
std::string one_line(const std::string& text);

/// How a Progress draws itself.
struct ProgressOptions {
  bool quiet = false;           ///< draw nothing
  std::optional<bool> tty;      ///< redraw in place; default: whether stderr is a terminal
  double delay_s = 0.5;         ///< draw nothing for work that finishes faster than this
  std::ostream* out = nullptr;  ///< where to draw; default std::cerr
  std::string unit = "frames";  ///< what is being counted
};

/// Progress of multi-frame work on stderr: count/total, rate and ETA. On a terminal one line is
/// redrawn with '\r' (at most 10 times a second); otherwise (a log, a pipe) a line is printed at
/// each 10 %. Nothing is drawn with --quiet or for work that ends within delay_s, so short runs
/// and error messages are not buried under progress lines. Destruction ends a drawn line.
class Progress {
 public:
  /// `label` prefixes each line (usually the command name); `total` may be 0 (nothing drawn).
  Progress(std::string label, std::size_t total, const GlobalOptions& g);
  Progress(std::string label, std::size_t total, ProgressOptions options);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// `done` items are complete (0..total).
  void update(std::size_t done);
  /// One more item is complete.
  void tick() { update(done_ + 1); }
  /// Draws the final state (if anything was drawn) and ends the line on a terminal.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string status() const;
  void draw_line(Clock::time_point now);

  std::string label_;
  std::size_t total_;
  ProgressOptions options_;
  bool tty_ = false;
  std::size_t done_ = 0;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_draw_{};
  int last_decile_ = 0;
  bool drawn_ = false;
  bool finished_ = false;
  std::size_t last_width_ = 0;
};

/// The dataset folders of `paths`: each folder itself when it holds camera.yaml (or is a TUM
/// sequence), else its immediate subfolders that do (a `synth --scenario train` output), sorted.
/// Throws BadInput for a missing folder or one that is neither.
std::vector<std::string> expand_dataset_folders(const std::vector<std::string>& paths);

}  // namespace orient::cli
