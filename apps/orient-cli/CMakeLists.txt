# orient-cli: one executable, one .cpp per command (register_<name> in commands.hpp).
# cli_common (exit codes, progress) is a library of its own so that tests/cli_test links it too.
add_library(orient_cli_common STATIC cli_common.cpp)
target_include_directories(orient_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(orient_cli_common PUBLIC orient::orient CLI11::CLI11 PRIVATE fmt::fmt)
target_compile_definitions(orient_cli_common PRIVATE ORIENT_VERSION="${PROJECT_VERSION}")
orient_target_defaults(orient_cli_common)

add_executable(orient-cli
  main.cpp
  demo.cpp
  info.cpp
  preview.cpp
  synth.cpp
  train_detector.cpp
  train_orientation.cpp
  detect.cpp
  eval_detect.cpp
  eval_common.cpp
  eval.cpp
  bench.cpp
)
target_link_libraries(orient-cli PRIVATE orient_cli_common orient::sim fmt::fmt nlohmann_json::nlohmann_json)
orient_target_defaults(orient-cli)
# The shipped models: found in the install tree or, uninstalled, in the source tree.
target_compile_definitions(orient-cli PRIVATE
  ORIENT_SOURCE_MODEL_DIR="${PROJECT_SOURCE_DIR}/models"
  ORIENT_INSTALL_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/orient/models")

if(ORIENT_INSTALL)
  install(TARGETS orient-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models DESTINATION ${CMAKE_INSTALL_DATADIR}/orient)
endif()
