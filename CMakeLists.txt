cmake_minimum_required(VERSION 3.16)
project(orient VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Where the people around a robot are and which way they face, from depth")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(ORIENT_MASTER_PROJECT OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(ORIENT_MASTER_PROJECT ON)
endif()
option(BUILD_SHARED_LIBS "Build orient as a shared library" OFF)
option(ORIENT_BUILD_TESTS "Build orient's tests" ${ORIENT_MASTER_PROJECT})
option(ORIENT_BUILD_APPS "Build orient-cli" ${ORIENT_MASTER_PROJECT})
option(ORIENT_BUILD_BENCH "Build the Google Benchmark suite" ${ORIENT_MASTER_PROJECT})
option(ORIENT_INSTALL "Generate the install target" ${ORIENT_MASTER_PROJECT})

list(PREPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(OrientWarnings)
include(GNUInstallDirs)

set(ORIENT_OPENCV_COMPONENTS core imgproc imgcodecs objdetect video videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS ${ORIENT_OPENCV_COMPONENTS})
find_package(libsvm REQUIRED)
find_package(liblinear REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_subdirectory(src)
if(ORIENT_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps)
endif()
if(ORIENT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ORIENT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

if(ORIENT_INSTALL)
  include(CMakePackageConfigHelpers)
  set(ORIENT_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/orient")
  install(DIRECTORY include/orient DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT orientTargets NAMESPACE orient:: DESTINATION "${ORIENT_CMAKE_DIR}")
  configure_package_config_file(cmake/orientConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/orientConfig.cmake" INSTALL_DESTINATION "${ORIENT_CMAKE_DIR}")
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/orientConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/orientConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/orientConfigVersion.cmake"
    cmake/Findlibsvm.cmake cmake/Findliblinear.cmake cmake/FindOpenCV.cmake
    DESTINATION "${ORIENT_CMAKE_DIR}")
endif()
