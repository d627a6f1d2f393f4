# Google Benchmark suite (built when the benchmark package is found): `orient_bench`.
# Run on an otherwise idle core, e.g. `build/bench/orient_bench --benchmark_filter=Render`.
add_executable(orient_bench
  detector_bench.cpp
  render_bench.cpp
  scenario_bench.cpp
  sensor_bench.cpp
  virtual_camera_bench.cpp
  stages_bench.cpp
)
target_link_libraries(orient_bench PRIVATE orient::sim benchmark::benchmark_main)
orient_target_defaults(orient_bench)
target_compile_definitions(orient_bench PRIVATE ORIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
