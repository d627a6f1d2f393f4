#include "orient/pipeline.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {

const std::string kModels = std::string(ORIENT_SOURCE_DIR) + "/models/";

// The diamond walk over 150 frames (the path's timing scales with the length); with this seed
// its walker, 1.1 m away at first, is found from about frame 22 on.
constexpr int kFirst = 25;
std::unique_ptr<sim::Scenario> walk() {
  sim::ScenarioParams p;
  p.name = "walk-diamond";
  p.seed = 26;
  p.frames = 150;
  return sim::Scenario::create(p);
}

TEST(Pipeline, TracksAndOrientsTheWalker) {
  const auto scenario = walk();
  const Camera camera = scenario->camera();
  const auto pipeline =
      Pipeline::create({}, camera, DetectorModel::load(kModels + "detector.model"),
                       load_orientation_model(kModels + "orientation.model"));
  int oriented = 0, close = 0;
  for (int i = kFirst; i < kFirst + 40; ++i) {
    const sim::SimFrame f = scenario->render(i);
    const PipelineStep step = pipeline->process(f.frame);
    EXPECT_EQ(step.result.frame, f.frame.number);
    EXPECT_GE(step.timings.total_ms, step.timings.detector_ms);
    for (const PersonEstimate& p : step.result.persons) {
      ASSERT_TRUE(p.orientation_deg && p.orientation_std_deg);
      ++oriented;
      if (!f.label.persons.empty() && f.label.persons[0].orientation_deg)
        close += abs_diff_deg(*p.orientation_deg, *f.label.persons[0].orientation_deg) < 30.0;
    }
  }
  EXPECT_GE(oriented, 25);
  EXPECT_GE(close, oriented * 3 / 4) << "most estimates within 30 degrees of the truth";
  pipeline->reset();
  EXPECT_TRUE(pipeline->process(scenario->render(kFirst).frame).result.persons.empty())
      << "after reset a track needs its hits again";
}

TEST(Pipeline, WithoutARegressorOnlyBoxesAndPositions) {
  const auto scenario = walk();
  const auto pipeline = Pipeline::create({}, scenario->camera(),
                                         DetectorModel::load(kModels + "detector.model"), nullptr);
  std::size_t persons = 0;
  for (int i = kFirst; i < kFirst + 6; ++i)
    for (const PersonEstimate& p : pipeline->process(scenario->render(i).frame).result.persons) {
      EXPECT_FALSE(p.orientation_deg.has_value());
      EXPECT_TRUE(p.speed_mps.has_value());
      ++persons;
    }
  EXPECT_GE(persons, 3u);
}

TEST(Pipeline, RefusesFramesOfAnotherSizeAndNonModels) {
  const auto scenario = walk();
  const auto pipeline = Pipeline::create({}, scenario->camera(),
                                         DetectorModel::load(kModels + "detector.model"), nullptr);
  DepthFrame small;
  small.depth = cv::Mat::zeros(10, 10, CV_16UC1);
  EXPECT_THROW(pipeline->process(small), BadInput);
  test_support::TempDir dir;
  std::ofstream(dir.file("x.model")) << "orient-detector\nversion 1\n";
  try {
    load_orientation_model(dir.file("x.model"));
    FAIL() << "a detector header was taken for an orientation model";
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), dir.file("x.model"));
    EXPECT_NE(e.reason().find("not an orient orientation model"), std::string::npos);
  }
  EXPECT_THROW(load_orientation_model(dir.file("missing.model")), BadInput);
}

}  // namespace
}  // namespace orient
