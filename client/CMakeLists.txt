# rstar-client: the tool's code is four libraries in four folders (namespace rstar::cli in all of
# them), tested in-process by tests/client, tests/load and tests/experiment; the executable is a
# shim over run_cli. The DDS client library rstar::client has its public headers in
# include/rstar/client/ and is installed and exported (see the top level).
#
#   rstar-client (main.cpp)
#     -> rstar::cli              cli/         the commands: their CLI11 options, run_cli
#          -> rstar::experiment  experiment/  the experiment harness: plan, run, fit, report,
#          |                                  plots, remote (whose runs go through the load engine)
#          |    -> rstar::load
#          -> rstar::load        load/        the load engine, its summary and records, histogram
#          -> rstar::client_common
#   rstar::experiment, rstar::load -> rstar::client_common  common/  what more than one room uses:
#       exit codes, InputError and Context, connection and planner options, the DDS path
#       (service), input reading, printing, pictures, record conversion
#   rstar::client_common -> rstar::client, rstar::core
# No edge points upwards: a room includes headers of its own folder and of the rooms below it.
# The rooms' headers are private to the tool and its tests, included as "cli/...", "load/...", ...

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
# Protobuf type appears in a header of the tool's libraries.
add_subdirectory(records)

add_library(rstar_client_common STATIC
  common/connection_options.cpp
  common/service.cpp
  common/planner_options.cpp
  common/input.cpp
  common/report.cpp
  common/record_convert.cpp
  common/picture.cpp
  common/robot_options.cpp)
add_library(rstar::client_common ALIAS rstar_client_common)
target_include_directories(rstar_client_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(rstar_client_common
  PUBLIC rstar::core rstar::client
  PRIVATE rstar_build_flags rstar::records CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::STB)

add_library(rstar_load STATIC
  load/histogram.cpp
  load/load_engine.cpp
  load/load_report.cpp)
add_library(rstar::load ALIAS rstar_load)
target_link_libraries(rstar_load
  PUBLIC rstar::client_common
  PRIVATE rstar_build_flags rstar::records Threads::Threads nlohmann_json::nlohmann_json)

add_library(rstar_experiment STATIC
  experiment/experiment_plan.cpp
  experiment/experiment_run.cpp
  experiment/experiment_remote.cpp
  experiment/experiment_report.cpp
  experiment/experiment_plots.cpp
  experiment/experiment_fit.cpp)
add_library(rstar::experiment ALIAS rstar_experiment)
target_link_libraries(rstar_experiment
  PUBLIC rstar::client_common
  PRIVATE rstar_build_flags rstar::load rstar::records Threads::Threads spdlog::spdlog)

add_library(rstar_cli STATIC
  cli/run_cli.cpp
  cli/plan_command.cpp
  cli/plan_picture.cpp
  cli/scen_command.cpp
  cli/generate_command.cpp
  cli/status_command.cpp
  cli/experiment_command.cpp
  cli/load_command.cpp)
add_library(rstar::cli ALIAS rstar_cli)
target_link_libraries(rstar_cli
  PUBLIC rstar::client_common rstar::experiment
  PRIVATE rstar_build_flags rstar::load Threads::Threads CLI11::CLI11 nlohmann_json::nlohmann_json
    spdlog::spdlog)
target_compile_definitions(rstar_cli PRIVATE RSTAR_VERSION="${PROJECT_VERSION}")

add_executable(rstar-client main.cpp)
target_link_libraries(rstar-client PRIVATE rstar_build_flags rstar_cli)
if(RSTAR_SANITIZE MATCHES "thread")
  # As rstar-server: Cyclone DDS is not built with TSan (see tests/wire/tsan_suppressions.cpp).
  target_sources(rstar-client PRIVATE ${PROJECT_SOURCE_DIR}/tests/wire/tsan_suppressions.cpp)
endif()
install(TARGETS rstar-client RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
