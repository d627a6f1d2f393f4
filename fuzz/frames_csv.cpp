// read_frames_csv on arbitrary text; what it returns is sorted, unique and rewritable.
#include "fuzz_support.hpp"
#include "orient/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = orient::fuzz::input_file(data, size, "frames.csv");
  orient::fuzz::expect_only_bad_input([&] {
    const orient::FramesCsv table = orient::read_frames_csv(path);
    for (std::size_t i = 1; i < table.frames.size(); ++i)
      if (table.frames[i].frame <= table.frames[i - 1].frame) std::abort();
    for (const orient::FrameInfo& f : table.frames)
      (void)orient::format_frames_csv_row(f, table.has_poses);  // InvalidParams escapes: a bug
  });
  return 0;
}
