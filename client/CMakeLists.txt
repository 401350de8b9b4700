# rstar-client: the command implementations are the library rstar_cli (tested in-process by
# tests/client); the executable is a shim over run_cli. The DDS client library rstar::client has its
# public headers in include/rstar/client/ and is installed and exported (see the top level).

# rstar::client: plain C++ headers (core types only), so the wire layer and Cyclone are private.
add_library(rstar_client
  src/client.cpp
  src/convert.cpp)
add_library(rstar::client ALIAS rstar_client)
set_target_properties(rstar_client PROPERTIES EXPORT_NAME client OUTPUT_NAME rstar_client)
target_include_directories(rstar_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rstar_client PUBLIC cxx_std_20)
target_link_libraries(rstar_client
  PUBLIC rstar::core
  PRIVATE rstar::wire rstar_build_flags Threads::Threads)
install(TARGETS rstar_client EXPORT rstarTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# rstar::records (Protobuf records of the experiment and the load tool) is linked privately: no
# Protobuf type appears in a cli/ header.
add_subdirectory(records)

add_library(rstar_cli STATIC
  cli/run_cli.cpp
  cli/planner_options.cpp
  cli/input.cpp
  cli/report.cpp
  cli/record_convert.cpp
  cli/picture.cpp
  cli/plan_command.cpp
  cli/scen_command.cpp
  cli/generate_command.cpp
  cli/status_command.cpp
  cli/service.cpp
  cli/experiment_plan.cpp
  cli/experiment_run.cpp
  cli/experiment_remote.cpp
  cli/experiment_report.cpp
  cli/experiment_plots.cpp
  cli/experiment_fit.cpp
  cli/experiment_command.cpp
  cli/histogram.cpp
  cli/load_engine.cpp
  cli/load_report.cpp
  cli/load_command.cpp)
# The CLI's headers are private to the tool and its tests: included as "cli/...".
target_include_directories(rstar_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(rstar_cli
  PUBLIC rstar::core rstar::client
  PRIVATE rstar_build_flags rstar::records Threads::Threads CLI11::CLI11 nlohmann_json::nlohmann_json
    spdlog::spdlog PkgConfig::STB)
target_compile_definitions(rstar_cli PRIVATE RSTAR_VERSION="${PROJECT_VERSION}")

add_executable(rstar-client main.cpp)
target_link_libraries(rstar-client PRIVATE rstar_build_flags rstar_cli)
if(RSTAR_SANITIZE MATCHES "thread")
  # As rstar-server: Cyclone DDS is not built with TSan (see tests/wire/tsan_suppressions.cpp).
  target_sources(rstar-client PRIVATE ${PROJECT_SOURCE_DIR}/tests/wire/tsan_suppressions.cpp)
endif()
install(TARGETS rstar-client RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
