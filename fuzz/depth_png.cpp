// read_depth_png on arbitrary bytes, with and without the camera size check.
#include "fuzz_support.hpp"
#include "orient/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = orient::fuzz::input_file(data, size, "depth.png");
  orient::fuzz::expect_only_bad_input([&] {
    const cv::Mat img = orient::read_depth_png(path);
    if (img.type() != CV_16UC1 || img.empty()) std::abort();  // the contract's promise
  });
  const orient::PinholeCamera camera{64, 48, 52.5, 52.5, 31.5, 23.5};
  orient::fuzz::expect_only_bad_input([&] {
    const cv::Mat img = orient::read_depth_png(path, &camera);
    if (img.cols != camera.width || img.rows != camera.height) std::abort();
  });
  return 0;
}
