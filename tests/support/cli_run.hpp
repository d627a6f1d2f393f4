#pragma once
// Running the built orient-cli from a test: arguments quoted for the shell, stdout and stderr
// captured to files in the test's folder (stderr is then not a terminal: no progress bar).

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifndef ORIENT_CLI
#error "ORIENT_CLI (the path of the orient-cli binary) must be defined by the build"
#endif

namespace orient::test_support {

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs orient-cli with `args`; `tmp` holds the captured output files.
inline CliRun run_cli(const std::filesystem::path& tmp, const std::vector<std::string>& args) {
  std::string cmd = shell_quote(ORIENT_CLI);
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  const std::filesystem::path out = tmp / "stdout.txt", err = tmp / "stderr.txt";
  cmd += " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace orient::test_support
