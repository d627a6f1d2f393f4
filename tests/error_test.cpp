#include "orient/error.hpp"

#include <gtest/gtest.h>

namespace orient {
namespace {

TEST(Error, BadInputNamesFileAndReason) {
  const BadInput e("data/camera.yaml", "camera_matrix missing");
  EXPECT_STREQ(e.what(), "data/camera.yaml: camera_matrix missing");
  EXPECT_EQ(e.file(), "data/camera.yaml");
  EXPECT_EQ(e.reason(), "camera_matrix missing");
  const std::runtime_error& base = e;  // catchable as a standard exception
  EXPECT_NE(std::string(base.what()).find("camera_matrix"), std::string::npos);
}

TEST(Error, InvalidParamsIsAnError) {
  try {
    throw InvalidParams("scale_step must be > 1");
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "scale_step must be > 1");
  }
}

}  // namespace
}  // namespace orient
