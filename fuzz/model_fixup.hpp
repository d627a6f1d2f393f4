#pragma once
// Model files guard each payload with its size and an FNV-1a 64 checksum, which random mutations
// almost never match: the checksum path would be all the fuzzer reaches. So before the input is
// written, every "payload_bytes N / payload_fnv1a64 H / <name>" triple gets the checksum of the N
// bytes that follow (or of what is left), and the loaders' payload parsers are fuzzed too.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace orient::fuzz {

inline std::uint64_t fnv1a64(const char* p, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

inline std::string fix_model_checksums(std::string s) {
  const std::string key = "\npayload_fnv1a64 ";
  for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + 1)) {
    // The payload_bytes line before, the section name line after.
    const std::size_t bytes_line = s.rfind("\npayload_bytes ", at);
    const std::size_t hash_begin = at + key.size();
    const std::size_t hash_end = s.find('\n', hash_begin);
    if (bytes_line == std::string::npos || hash_end == std::string::npos) break;
    const std::size_t name_end = s.find('\n', hash_end + 1);
    if (name_end == std::string::npos) break;
    const unsigned long long n = std::strtoull(s.c_str() + bytes_line + 15, nullptr, 10);
    const std::size_t start = name_end + 1;
    const std::size_t len =
        static_cast<std::size_t>(std::min<unsigned long long>(n, s.size() - start));
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(fnv1a64(s.data() + start, len)));
    s.replace(hash_begin, hash_end - hash_begin, hex);
  }
  return s;
}

}  // namespace orient::fuzz
