#pragma once
// What the benchmark files share: the source tree's models and the pipeline over fixed frames.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "orient/pipeline.hpp"

namespace orient::bench {

inline const std::string kModels = std::string(ORIENT_SOURCE_DIR) + "/models/";

/// The pipeline (shipped detector, `regressor` or none) over `frames`, cycled with the clock
/// running on so that tracks carry over; reports persons per frame.
inline void run_pipeline(benchmark::State& state, const Camera& camera,
                         const std::vector<DepthFrame>& frames, const PipelineParams& params,
                         std::shared_ptr<const OrientationRegressor> regressor) {
  const auto pipeline = Pipeline::create(params, camera,
                                         DetectorModel::load(kModels + "detector.model"),
                                         std::move(regressor));
  std::size_t i = 0, persons = 0;
  for (auto _ : state) {
    DepthFrame f = frames[i % frames.size()];
    f.timestamp_s = static_cast<double>(i++) / 30.0;
    persons += pipeline->process(f).result.persons.size();
  }
  state.counters["persons/frame"] =
      static_cast<double>(persons) / static_cast<double>(state.iterations());
}

}  // namespace orient::bench
