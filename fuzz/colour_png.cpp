// read_colour_png on arbitrary bytes: any 8-bit PNG becomes BGR, everything else BadInput.
#include "fuzz_support.hpp"
#include "orient/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = orient::fuzz::input_file(data, size, "colour.png");
  orient::fuzz::expect_only_bad_input([&] {
    const cv::Mat img = orient::read_colour_png(path);
    if (img.type() != CV_8UC3 || img.empty()) std::abort();
  });
  return 0;
}
