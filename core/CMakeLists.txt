add_library(rstar_core
  src/grid.cpp
  src/cost_model.cpp
  src/status.cpp
  src/rstar_params.cpp
  src/circle.cpp
  src/path.cpp
  src/engine.cpp
  src/astar.cpp
  src/rstar.cpp
  src/map_io.cpp
  src/testbed.cpp
  src/costmap.cpp)
add_library(rstar::core ALIAS rstar_core)
set_target_properties(rstar_core PROPERTIES EXPORT_NAME core OUTPUT_NAME rstar_core)
target_include_directories(rstar_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rstar_core PUBLIC cxx_std_20)
target_link_libraries(rstar_core PRIVATE rstar_build_flags yaml-cpp)
install(TARGETS rstar_core EXPORT rstarTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
target_sources(rstar_core PRIVATE src/map_frame.cpp src/endpoints.cpp src/smoothing.cpp)
