// read_labels on arbitrary text; every label it returns formats and parses back equal.
#include "fuzz_support.hpp"
#include "orient/labels.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = orient::fuzz::input_file(data, size, "labels.jsonl");
  orient::fuzz::expect_only_bad_input([&] {
    for (const auto& [frame, label] : orient::read_labels(path)) {
      if (frame != label.frame) std::abort();
      if (orient::parse_label_line(orient::format_label_line(label), "again", 1) != label)
        std::abort();
    }
  });
  return 0;
}
