# libFuzzer targets, one per parser (docs/reliability.md). Configure with clang and
# -DORIENT_BUILD_FUZZ=ON (scripts/fuzz.sh does): the library is then instrumented for coverage and
# built with AddressSanitizer and UndefinedBehaviorSanitizer, and each target links libFuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ORIENT_BUILD_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
endif()

set(ORIENT_FUZZ_SANITIZERS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
  -fno-sanitize-recover=all)
target_compile_options(orient PRIVATE ${ORIENT_FUZZ_SANITIZERS})
target_link_options(orient INTERFACE -fsanitize=address,undefined)

# orient_add_fuzzer(<name>): fuzz/<name>.cpp -> executable fuzz_<name>.
function(orient_add_fuzzer name)
  add_executable(fuzz_${name} ${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE orient::orient)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(fuzz_${name} PRIVATE ORIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(fuzz_${name} PRIVATE ${ORIENT_FUZZ_SANITIZERS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  orient_target_warnings(fuzz_${name})
endfunction()

orient_add_fuzzer(depth_png)
orient_add_fuzzer(colour_png)
orient_add_fuzzer(camera_yaml)
orient_add_fuzzer(frames_csv)
orient_add_fuzzer(labels_jsonl)
orient_add_fuzzer(detector_model)
orient_add_fuzzer(orientation_model)
orient_add_fuzzer(pipeline)
