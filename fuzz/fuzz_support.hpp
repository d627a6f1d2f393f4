#pragma once
// Shared by the fuzz targets: the parsers take paths, so each input goes through a file. Only
// BadInput is an accepted outcome; any other exception escapes, std::terminate aborts and
// libFuzzer reports the input as a crash (the API promises BadInput for bad files).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "orient/error.hpp"

namespace orient::fuzz {

/// Writes the input to a file of this process (one per target, overwritten per input) and
/// returns its path. /dev/shm when there is one: no disk traffic per execution.
inline const std::string& input_file(const std::uint8_t* data, std::size_t size, const char* name) {
  static const std::string path = [&] {
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    return std::string(dir) + "/orient-fuzz-" + std::to_string(getpid()) + "-" + name;
  }();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();  // the harness itself failed, not the parser
  return path;
}

/// Runs `f`, accepting BadInput (the documented failure) and nothing else.
template <typename F>
void expect_only_bad_input(F&& f) {
  try {
    f();
  } catch (const BadInput&) {
  }
}

}  // namespace orient::fuzz
