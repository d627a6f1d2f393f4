add_library(orient_sim
  body.cpp
  motion.cpp
  render.cpp
  scene.cpp
  sensor.cpp
  depth_stats.cpp
  scenario.cpp
)
add_library(orient::sim ALIAS orient_sim)
set_target_properties(orient_sim PROPERTIES EXPORT_NAME sim VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_link_libraries(orient_sim PUBLIC orient PRIVATE fmt::fmt Threads::Threads)
orient_target_defaults(orient_sim)
