find_package(GTest REQUIRED)
include(GoogleTest)

# Where the Moving AI and ROS benchmark maps are; tests that need them skip with a message when
# the folder is absent (CI always has it).
set(RSTAR_MAPS_DIR "${PROJECT_SOURCE_DIR}/../shared/maps" CACHE PATH "Benchmark maps folder")

# rstar_add_test(NAME SOURCES... [HEAVY] [LIBS libs...])
# HEAVY: the tests load the machine (floods, many server processes, network namespaces): each runs
# alone (RUN_SERIAL), so that no test whose outcome waits on DDS discovery or a worker's progress
# runs beside it on CI's two cores. The same property goes on the heavy tests added with add_test.
# Every test is labelled with its executable's name (ctest -L '^server_test$', tests/flake_rate.sh).
function(rstar_add_test name)
  cmake_parse_arguments(ARG "HEAVY" "" "LIBS" ${ARGN})
  set(serial "")
  if(ARG_HEAVY)
    set(serial RUN_SERIAL TRUE)
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  # Under TSan every test carries the Cyclone suppressions (tests/wire/tsan_suppressions.cpp),
  # whether or not it lists them: any test may create a participant.
  if(RSTAR_SANITIZE MATCHES "thread" AND NOT ARG_UNPARSED_ARGUMENTS MATCHES "tsan_suppressions")
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/wire/tsan_suppressions.cpp)
  endif()
  target_link_libraries(${name} PRIVATE rstar_build_flags rstar_test_support GTest::gtest_main
    ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ${serial} LABELS ${name} ENVIRONMENT "RSTAR_MAPS_DIR=${RSTAR_MAPS_DIR}"
      ENVIRONMENT_MODIFICATION
        "CYCLONEDDS_URI=set:file://${PROJECT_SOURCE_DIR}/idl/cyclonedds-loopback.xml")
endfunction()

# Child processes for the tests and the benchmarks (no GoogleTest: the benchmarks link it too).
add_library(rstar_test_process STATIC support/child_process.cpp)
target_include_directories(rstar_test_process PUBLIC support)
target_link_libraries(rstar_test_process PRIVATE rstar_build_flags)

add_library(rstar_test_support STATIC support/test_support.cpp support/temp_dir.cpp
  support/path_oracle.cpp)
target_include_directories(rstar_test_support PUBLIC support)
target_link_libraries(rstar_test_support PUBLIC rstar::core rstar_test_process GTest::gtest
  PRIVATE rstar_build_flags)

add_subdirectory(core)
if(RSTAR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(io)
add_subdirectory(client)
add_subdirectory(wire)
add_subdirectory(server)
add_subdirectory(experiment)
add_subdirectory(client_dds)
add_subdirectory(docker)
add_subdirectory(load)
add_subdirectory(scale)
add_subdirectory(fuzz)
add_subdirectory(security)
add_subdirectory(netns)
add_subdirectory(meta)
