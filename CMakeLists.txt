cmake_minimum_required(VERSION 3.25)
project(rstar VERSION 0.1.0 DESCRIPTION "Networked grid path planning with R*" LANGUAGES C CXX)

option(RSTAR_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(RSTAR_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(RSTAR_WERROR "Treat compiler warnings as errors" OFF)
set(RSTAR_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address,undefined' or 'thread'")
option(RSTAR_NATIVE "Optimise for the building machine (-march=native)" ON)
option(RSTAR_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies ASan + UBSan)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# Project-wide compile flags live on one interface target that every rstar target links privately.
add_library(rstar_build_flags INTERFACE)
target_compile_options(rstar_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  # GCC 12 reports false -Wrestrict errors inside libstdc++'s string concatenation at -O3
  # (GCC PR 105651); the warning stays on for other compilers.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${RSTAR_WERROR}>:-Werror>
  $<$<AND:$<BOOL:${RSTAR_NATIVE}>,$<CONFIG:Release,RelWithDebInfo>>:-march=native>)
if(RSTAR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RSTAR_FUZZ=ON needs clang (CC=clang CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(RSTAR_SANITIZE AND NOT RSTAR_SANITIZE STREQUAL "address,undefined")
    message(FATAL_ERROR "RSTAR_FUZZ=ON builds with address,undefined; RSTAR_SANITIZE='${RSTAR_SANITIZE}'")
  endif()
  # Every library is instrumented for coverage; only the fuzz targets link libFuzzer's main.
  set(RSTAR_SANITIZE "address,undefined")
  target_compile_options(rstar_build_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(RSTAR_SANITIZE)
  target_compile_options(rstar_build_flags INTERFACE -fsanitize=${RSTAR_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(rstar_build_flags INTERFACE -fsanitize=${RSTAR_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(core)
find_package(CycloneDDS REQUIRED)
add_subdirectory(idl)
add_subdirectory(server)
add_subdirectory(client)

if(RSTAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RSTAR_FUZZ AND NOT RSTAR_BUILD_TESTS)
  add_subdirectory(tests/fuzz)  # (with the tests, tests/ adds it)
endif()

# ---- Install and export: find_package(rstar CONFIG) gives rstar::client, rstar::core and
# rstar::wire (each target's install(TARGETS ... EXPORT rstarTargets) is beside it). The build
# flags target comes along because the static libraries link it privately; consumers get only its
# link options (the sanitizers of a sanitized build), not its warnings.
include(CMakePackageConfigHelpers)
set(RSTAR_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/rstar)
set_target_properties(rstar_build_flags PROPERTIES EXPORT_NAME build_flags)
install(TARGETS rstar_build_flags EXPORT rstarTargets)
install(EXPORT rstarTargets NAMESPACE rstar:: DESTINATION ${RSTAR_INSTALL_CMAKEDIR})
configure_package_config_file(client/cmake/rstarConfig.cmake.in
  ${PROJECT_BINARY_DIR}/rstarConfig.cmake
  INSTALL_DESTINATION ${RSTAR_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rstarConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rstarConfig.cmake ${PROJECT_BINARY_DIR}/rstarConfigVersion.cmake
  DESTINATION ${RSTAR_INSTALL_CMAKEDIR})
