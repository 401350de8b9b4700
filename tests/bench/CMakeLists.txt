find_package(benchmark REQUIRED)
add_executable(rstar_bench bench_planners.cpp)
target_link_libraries(rstar_bench PRIVATE rstar_build_flags rstar::core benchmark::benchmark)
target_compile_definitions(rstar_bench PRIVATE
  RSTAR_DEFAULT_MAPS_DIR="${RSTAR_MAPS_DIR}")

# The service's overhead over planning and its throughput against an rstar-server process, beside
# ddsperf for the transport's floor (prints figures; not a test).
add_executable(rstar_service_bench service_bench.cpp)
target_link_libraries(rstar_service_bench PRIVATE rstar_build_flags rstar::client rstar::wire
  rstar_test_process Threads::Threads)
add_dependencies(rstar_service_bench rstar-server)
target_compile_definitions(rstar_service_bench PRIVATE
  RSTAR_SERVER_EXE="$<TARGET_FILE:rstar-server>"
  RSTAR_LOOPBACK_CONFIG="${PROJECT_SOURCE_DIR}/idl/cyclonedds-loopback.xml")

# The wire conversions of a request's grid (prints figures; not a test).
add_executable(rstar_wire_bench bench_wire.cpp)
target_link_libraries(rstar_wire_bench PRIVATE rstar_build_flags rstar::wire benchmark::benchmark)

# What one request can cost a worker: time, expansions and peak RSS of weighted A* and R* at their
# extreme accepted parameters on a 4096² grid with a wall, each run in a forked child (prints
# figures; not a test).
add_executable(rstar_bounds_bench bench_bounds.cpp)
target_link_libraries(rstar_bounds_bench PRIVATE rstar_build_flags rstar::core)

# What smoothing costs beside planning, and the lengths it saves (prints figures; not a test).
add_executable(rstar_smoothing_bench bench_smoothing.cpp)
target_link_libraries(rstar_smoothing_bench PRIVATE rstar_build_flags rstar::core)
target_compile_definitions(rstar_smoothing_bench PRIVATE
  RSTAR_DEFAULT_MAPS_DIR="${RSTAR_MAPS_DIR}")

# The footprint and the cost layer: the distance transform, inflate and the inflation costs per
# cell, and A* without and with a cost layer (prints figures; not a test).
add_executable(rstar_costmap_bench bench_costmap.cpp)
target_link_libraries(rstar_costmap_bench PRIVATE rstar_build_flags rstar::core
  benchmark::benchmark)
target_compile_definitions(rstar_costmap_bench PRIVATE
  RSTAR_DEFAULT_MAPS_DIR="${RSTAR_MAPS_DIR}")

# What a robot's footprint costs a request on a held map: the server's robot part with the
# footprint cache, against the request without one (prints figures; not a test).
add_executable(rstar_robot_bench bench_robot.cpp)
target_link_libraries(rstar_robot_bench PRIVATE rstar_build_flags rstar_server_internal)
target_compile_definitions(rstar_robot_bench PRIVATE
  RSTAR_DEFAULT_MAPS_DIR="${RSTAR_MAPS_DIR}")
