// DetectorModel::load on arbitrary bytes (checksums fixed up, see model_fixup.hpp). A model it
// returns must have as many weights as its layout's features.
#include "fuzz_support.hpp"
#include "model_fixup.hpp"
#include "orient/detector.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text =
      orient::fuzz::fix_model_checksums(std::string(reinterpret_cast<const char*>(data), size));
  const std::string& path = orient::fuzz::input_file(
      reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "detector.model");
  orient::fuzz::expect_only_bad_input([&] {
    const orient::DetectorModel model = orient::DetectorModel::load(path);
    if (model.weights().size() != static_cast<std::size_t>(model.layout().feature_size()))
      std::abort();
  });
  return 0;
}
