# The library: core value types, the data contract and the pipeline's stages.
add_library(orient
  core/angles.cpp
  core/box.cpp
  core/camera.cpp
  core/depth_frame.cpp
  core/error.cpp
  io/dataset.cpp
  io/depth_source.cpp
  io/labels.cpp
  io/results.cpp
  core/kalman.cpp
  core/kernel_svm.cpp
  core/model_file.cpp
  core/virtual_camera.cpp
  viz/draw.cpp
  detector/depth_window.cpp
  detector/detector_trainer.cpp
  detector/hog_depth.cpp
  detector/hog_features.cpp
  detector/nms.cpp
  detector/proposals.cpp
  detector/svm_model.cpp
  detector/verifier.cpp
  tracker/assignment.cpp
  tracker/box_tracker.cpp
  tracker/world_tracker.cpp
  tracker/position.cpp
  orientation/contours.cpp
  orientation/profile_regressor.cpp
  orientation/hog_regressor.cpp
  orientation/orientation_tracker.cpp
  orientation/face_cue.cpp
  pipeline/pipeline.cpp
  eval/detection_metrics.cpp
  eval/orientation_metrics.cpp
)
add_library(orient::orient ALIAS orient)
set_target_properties(orient PROPERTIES EXPORT_NAME orient VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_compile_features(orient PUBLIC cxx_std_17)
target_include_directories(orient PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(orient
  PUBLIC Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE libsvm::libsvm liblinear::liblinear fmt::fmt ZLIB::ZLIB
          $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
orient_target_defaults(orient)

# The simulator: a library of its own so robot code need not link it.
add_subdirectory(sim)

if(ORIENT_INSTALL)
  install(TARGETS orient orient_sim EXPORT orientTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
