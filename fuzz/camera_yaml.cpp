// read_camera_yaml on arbitrary text (OpenCV FileStorage form and the ROS forms). A camera it
// returns must validate and survive write_camera_yaml + read_camera_yaml unchanged.
#include <fstream>

#include "fuzz_support.hpp"
#include "orient/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = orient::fuzz::input_file(data, size, "camera.yaml");
  orient::fuzz::expect_only_bad_input([&] {
    const orient::Camera camera = orient::read_camera_yaml(path);
    camera.validate();
    const std::string again = path + ".out";
    orient::write_camera_yaml(again, camera);
    if (!(orient::read_camera_yaml(again) == camera)) std::abort();
  });
  return 0;
}
