#include "cli_common.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <utility>

#include "orient/error.hpp"

#ifndef ORIENT_VERSION
#error "ORIENT_VERSION must be defined by the build"
#endif

namespace orient::cli {
namespace {

constexpr const char* kProgram = "orient-cli";

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0.0) return "?";
  const long total = std::lround(s);
  if (total < 60) return fmt::format("{} s", total);
  if (total < 3600) return fmt::format("{} min {:02d} s", total / 60, total % 60);
  return fmt::format("{} h {:02d} min", total / 3600, (total % 3600) / 60);
}

}  // namespace

void add_global_options(CLI::App& app, GlobalOptions& g) {
  app.add_flag("-q,--quiet", g.quiet, "No progress display");
  app.set_version_flag("--version", std::string(kProgram) + " " + ORIENT_VERSION);
  app.require_subcommand(1);
  // Global options may also follow the command: `orient-cli info DIR --quiet`.
  app.fallthrough();
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string(kProgram) + ": usage error: " + one_line(e.what()) + "\nRun '" + kProgram +
           " --help' for more information.\n";
  });
}

std::string one_line(const std::string& text) {
  std::string s = text;
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
  return s;
}

int run(CLI::App& app, int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    app.parse(argc, argv);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const BadInput& e) {
    err << kProgram << ": error: " << one_line(e.what()) << std::endl;
    return kExitBadInput;
  } catch (const InvalidParams& e) {
    err << kProgram << ": error: " << one_line(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::exception& e) {
    err << kProgram << ": internal error: " << one_line(e.what()) << std::endl;
    return kExitInternal;
  } catch (...) {
    err << kProgram << ": internal error: unknown exception" << std::endl;
    return kExitInternal;
  }
}

// ---- Progress ---------------------------------------------------------------------------------

Progress::Progress(std::string label, std::size_t total, const GlobalOptions& g)
    : Progress(std::move(label), total, [&] {
        ProgressOptions o;
        o.quiet = g.quiet;
        return o;
      }()) {}

Progress::Progress(std::string label, std::size_t total, ProgressOptions options)
    : label_(std::move(label)), total_(total), options_(std::move(options)) {
  if (!options_.out) options_.out = &std::cerr;
  tty_ = options_.tty ? *options_.tty : (options_.out == &std::cerr && ::isatty(STDERR_FILENO));
}

Progress::~Progress() {
  // A destructor must not throw; a failed write to stderr is not worth reporting.
  try {
    if (drawn_ && tty_ && !finished_) *options_.out << '\n' << std::flush;
  } catch (...) {
  }
}

std::string Progress::status() const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double eta = rate > 0.0 ? static_cast<double>(total_ - done_) / rate : NAN;
  return fmt::format("{}/{} {}, {:.1f} {}/s, ETA {}", done_, total_, options_.unit, rate,
                     options_.unit, duration_text(eta));
}

void Progress::draw_line(Clock::time_point now) {
  const int percent = static_cast<int>(100 * done_ / total_);
  constexpr int kBar = 24;
  const int filled = static_cast<int>(kBar * done_ / total_);
  std::string line = fmt::format("{}: [{}{}] {:3d}% {}", label_, std::string(filled, '#'),
                                 std::string(kBar - filled, '.'), percent, status());
  const std::size_t width = line.size();
  if (width < last_width_) line += std::string(last_width_ - width, ' ');  // erase the old tail
  last_width_ = width;
  *options_.out << '\r' << line << std::flush;
  drawn_ = true;
  last_draw_ = now;
}

void Progress::update(std::size_t done) {
  if (options_.quiet || total_ == 0 || finished_) return;
  done_ = std::min(done, total_);
  const Clock::time_point now = Clock::now();
  if (std::chrono::duration<double>(now - start_).count() < options_.delay_s) return;
  if (tty_) {
    if (!drawn_ || done_ == total_ || now - last_draw_ >= std::chrono::milliseconds(100))
      draw_line(now);
    return;
  }
  const int decile = static_cast<int>(10 * done_ / total_);
  if (decile <= last_decile_) return;
  last_decile_ = decile;
  *options_.out << fmt::format("{}: {}% ({})\n", label_, decile * 10, status()) << std::flush;
  drawn_ = true;
  last_draw_ = now;
}

void Progress::finish() {
  if (finished_) return;
  if (drawn_ && tty_) {
    draw_line(Clock::now());  // the last update may have been throttled
    *options_.out << '\n' << std::flush;
  }
  finished_ = true;
}

std::vector<std::string> expand_dataset_folders(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const std::string& p : paths) {
    const fs::path dir(p);
    if (!fs::is_directory(dir)) throw BadInput(p, "no such folder");
    if (fs::exists(dir / "camera.yaml") || fs::exists(dir / "depth.txt")) {
      out.push_back(p);
      continue;
    }
    std::vector<std::string> subs;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_directory() && fs::exists(e.path() / "camera.yaml"))
        subs.push_back(e.path().string());
    if (subs.empty()) throw BadInput(p, "neither a dataset folder nor a folder of dataset folders");
    std::sort(subs.begin(), subs.end());
    out.insert(out.end(), subs.begin(), subs.end());
  }
  return out;
}


}  // namespace orient::cli
