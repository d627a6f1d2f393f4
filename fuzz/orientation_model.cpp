// load_orientation_model (HOG and profile regressors, chosen by the first line) on arbitrary
// bytes, checksums fixed up (model_fixup.hpp).
#include "fuzz_support.hpp"
#include "model_fixup.hpp"
#include "orient/pipeline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text =
      orient::fuzz::fix_model_checksums(std::string(reinterpret_cast<const char*>(data), size));
  const std::string& path = orient::fuzz::input_file(
      reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "orientation.model");
  orient::fuzz::expect_only_bad_input([&] { (void)orient::load_orientation_model(path); });
  return 0;
}
