# rstar-client: the command implementations are the library rstar_cli (tested in-process by
# tests/client); the executable is a shim over run_cli. The DDS client library rstar::client joins
# this folder later with its public headers in include/rstar/client/.

add_library(rstar_cli STATIC
  cli/run_cli.cpp
  cli/planner_options.cpp
  cli/input.cpp
  cli/report.cpp
  cli/picture.cpp
  cli/plan_command.cpp
  cli/scen_command.cpp
  cli/generate_command.cpp)
# The CLI's headers are private to the tool and its tests: included as "cli/...".
target_include_directories(rstar_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(rstar_cli
  PUBLIC rstar::core
  PRIVATE rstar_build_flags CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog PkgConfig::STB)

add_executable(rstar-client main.cpp)
target_link_libraries(rstar-client PRIVATE rstar_build_flags rstar_cli)
install(TARGETS rstar-client RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
