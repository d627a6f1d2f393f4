// orient-cli train-orientation end to end (the built binary on a small simulated folder): the
// regressor options reach the model file.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/cli_run.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {
namespace fs = std::filesystem;

using orient::test_support::CliRun;
using orient::test_support::read_file;
using orient::test_support::run_cli;
using orient::test_support::TempDir;

TEST(CliTrainOrientation, TheOptionsReachTheModelFile) {
  TempDir tmp;
  const fs::path ds = tmp.path() / "static";
  CliRun r = run_cli(tmp.path(), {"--quiet", "synth", "--scenario", "static", "--frames", "24",
                                  "--seed", "902", "--out", ds.string()});
  ASSERT_EQ(r.code, 0) << r.err;

  // The default: virtual camera crops.
  const fs::path virtual_model = tmp.path() / "v.model";
  r = run_cli(tmp.path(), {"--quiet", "train-orientation", ds.string(), "--components", "8",
                           "--out", virtual_model.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string v = read_file(virtual_model);
  EXPECT_NE(v.find("\ncomponents 8\n"), std::string::npos);
  EXPECT_NE(v.find("\ntarget sin_cos_of_virtual_axis_relative_angle\n"), std::string::npos);

  const fs::path range_model = tmp.path() / "r.model";
  r = run_cli(tmp.path(), {"--quiet", "train-orientation", ds.string(), "--range-crops",
                           "--gamma-scale", "4", "--out", range_model.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string g = read_file(range_model);
  EXPECT_NE(g.find("\ntarget sin_cos_of_ray_relative_angle\n"), std::string::npos);
  EXPECT_NE(g.find("\ncomponents 48\n"), std::string::npos);
  // libsvm's model text carries gamma = gamma_scale / 1010 raw features.
  EXPECT_NE(g.find("\ngamma 0.0039603960396039"), std::string::npos);

  r = run_cli(tmp.path(), {"--quiet", "train-orientation", ds.string(), "--components", "0",
                           "--out", (tmp.path() / "bad.model").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("components"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace orient
