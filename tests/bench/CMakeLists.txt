find_package(benchmark REQUIRED)
add_executable(rstar_bench bench_planners.cpp)
target_link_libraries(rstar_bench PRIVATE rstar_build_flags rstar::core benchmark::benchmark)
target_compile_definitions(rstar_bench PRIVATE
  RSTAR_DEFAULT_MAPS_DIR="${RSTAR_MAPS_DIR}")
