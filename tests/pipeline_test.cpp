#include "orient/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"
#include "support/diamond_walk.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {

const std::string kModels = std::string(ORIENT_SOURCE_DIR) + "/models/";

// The diamond walk over 150 frames (the path's timing scales with the length); with this seed
// its walker, 1.1 m away at first, is found from about frame 22 on.
constexpr int kFirst = 25;
std::unique_ptr<sim::Scenario> walk() { return test_support::diamond_walk(150); }

TEST(Pipeline, TracksAndOrientsTheWalker) {
  const auto scenario = walk();
  const Camera camera = scenario->camera();
  const auto pipeline =
      Pipeline::create({}, camera, DetectorModel::load(kModels + "detector.model"),
                       load_orientation_model(kModels + "orientation.model"));
  int oriented = 0, close = 0, last_id = 0;
  for (int i = kFirst; i < kFirst + 40; ++i) {
    const sim::SimFrame f = scenario->render(i);
    const PipelineStep step = pipeline->process(f.frame);
    for (const PersonEstimate& p : step.result.persons) last_id = std::max(last_id, p.track_id);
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
  const auto again = pipeline->process(scenario->render(kFirst).frame).result.persons;
  ASSERT_FALSE(again.empty()) << "a recording's first frame reports its people";
  for (const PersonEstimate& p : again)
    EXPECT_GT(p.track_id, last_id) << "after reset the tracks start afresh";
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

// The moving-camera scenario over 5 s: the robot yaws by up to ~40 deg/s and drives while two
// people walk; or the same people before a still camera. Rendered once per test program.
const std::vector<sim::SimFrame>& moving_frames(bool still) {
  static std::map<bool, std::vector<sim::SimFrame>> cache;
  std::vector<sim::SimFrame>& frames = cache[still];
  if (frames.empty()) {
    sim::ScenarioParams p;
    p.name = "moving-camera";
    p.seed = 43;
    p.frames = 150;
    p.still_camera = still;
    const auto s = sim::Scenario::create(p);
    for (int i = 0; i < s->size(); ++i) frames.push_back(s->render(i));
  }
  return frames;
}

const Camera& moving_camera() {
  static const Camera camera = [] {
    sim::ScenarioParams p;
    p.name = "moving-camera";
    return sim::Scenario::create(p)->camera();
  }();
  return camera;
}

struct WorldRun {
  int persons = 0, with_world = 0;
  double world_error_m = 0.0;    ///< mean floor distance to the labelled world position
  double yaw_error_deg = 0.0;    ///< mean |psi_W - truth|
  double walking_error_deg = 0.0;  ///< mean theta error in W of people labelled walking
};

// The pipeline over the frames; each reported person is scored against the labelled one nearest
// on the floor of G (within 0.5 m). The walking direction is scored in W (the reported G angle
// plus the frame's heading), against the labelled world positions' direction over +-0.1 s.
WorldRun run_world(const std::vector<sim::SimFrame>& frames, bool use_poses) {
  PipelineParams params;
  params.use_poses = use_poses;
  const Camera& camera = moving_camera();
  const auto pipeline =
      Pipeline::create(params, camera, DetectorModel::load(kModels + "detector.model"),
                       load_orientation_model(kModels + "orientation.model"));
  const auto world_xy = [&](std::size_t k, int id) -> std::optional<Eigen::Vector2d> {
    if (k >= frames.size()) return std::nullopt;
    for (const PersonLabel& l : frames[k].label.persons)
      if (l.id == id) return l.world_position_m->head<2>();
    return std::nullopt;
  };
  WorldRun r;
  int walking = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const sim::SimFrame& f = frames[i];
    const double heading =
        ground_heading_in_world_deg(world_from_ground(*f.frame.world_from_camera, camera.ground));
    for (const PersonEstimate& p : pipeline->process(f.frame).result.persons) {
      const PersonLabel* truth = nullptr;
      for (const PersonLabel& l : f.label.persons)
        if ((l.position_m->head<2>() - p.position_m.head<2>()).norm() < 0.5) truth = &l;
      if (!truth) continue;
      ++r.persons;
      const auto before = i >= 3 ? world_xy(i - 3, truth->id) : std::nullopt;
      const auto after = world_xy(i + 3, truth->id);
      if (p.walking_direction_deg && truth->walking.value_or(false) && before && after) {
        const Eigen::Vector2d v = *after - *before;
        r.walking_error_deg +=
            abs_diff_deg(*p.walking_direction_deg + heading, rad2deg(std::atan2(v.x(), -v.y())));
        ++walking;
      }
      if (!p.world_position_m) continue;
      ++r.with_world;
      r.world_error_m += (p.world_position_m->head<2>() - truth->world_position_m->head<2>()).norm();
      if (p.world_yaw_deg) r.yaw_error_deg += abs_diff_deg(*p.world_yaw_deg, *truth->world_yaw_deg);
    }
  }
  if (r.with_world > 0) {
    r.world_error_m /= r.with_world;
    r.yaw_error_deg /= r.with_world;
  }
  r.walking_error_deg = walking > 0 ? r.walking_error_deg / walking : 180.0;
  return r;
}

TEST(Pipeline, WithCameraPosesPeopleAreFilteredInTheWorldFrame) {
  const WorldRun r = run_world(moving_frames(false), true);
  ASSERT_GE(r.persons, 150);
  EXPECT_EQ(r.with_world, r.persons) << "every person has a world position";
  EXPECT_LT(r.world_error_m, 0.06);
  EXPECT_LT(r.yaw_error_deg, 10.0);
  EXPECT_EQ(run_world(moving_frames(false), false).with_world, 0)
      << "use_poses = false: everything stays in G";
}

TEST(Pipeline, WalkingDirectionsWithAMovingCameraMatchAStillOne) {
  const double with_poses = run_world(moving_frames(false), true).walking_error_deg;
  const double image_frame = run_world(moving_frames(false), false).walking_error_deg;
  const double still = run_world(moving_frames(true), true).walking_error_deg;
  EXPECT_LT(with_poses, 1.5 * still + 2.0);
  EXPECT_GT(image_frame, 3.0 * with_poses) << "the camera's ego-motion spoils image-frame filtering";
}

TEST(Pipeline, AFrameWithoutAPoseHoldsTheLatestAndTimeGoingBackRestarts) {
  const auto pipeline = Pipeline::create({}, moving_camera(),
                                         DetectorModel::load(kModels + "detector.model"), nullptr);
  int world = 0, persons = 0;
  for (std::size_t i = 0; i < 40; ++i) {
    DepthFrame frame = moving_frames(false)[i].frame;
    if (i >= 25) frame.world_from_camera.reset();
    const PipelineStep step = pipeline->process(frame);
    EXPECT_FALSE(step.restarted);
    for (const PersonEstimate& p : step.result.persons) {
      ++persons;
      world += p.world_position_m.has_value();
    }
  }
  EXPECT_GT(persons, 20);
  EXPECT_EQ(world, persons) << "the frames without a pose keep the latest one";
  EXPECT_TRUE(pipeline->process(moving_frames(false)[0].frame).restarted);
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
