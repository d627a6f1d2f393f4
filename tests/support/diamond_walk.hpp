#pragma once
// The diamond walk the pipeline tests run on: seed 26, whose walker starts 1.1 m away and is
// found from about frame 22 on. The path's timing scales with the number of frames.

#include <memory>

#include "orient/sim/scenario.hpp"

namespace orient::test_support {

inline std::unique_ptr<sim::Scenario> diamond_walk(int frames) {
  sim::ScenarioParams p;
  p.name = "walk-diamond";
  p.seed = 26;
  p.frames = frames;
  return sim::Scenario::create(p);
}

}  // namespace orient::test_support
