# The planning server: the library rstar::server (tested in-process by tests/server) and the thin
# executable rstar-server over run_server().

add_library(rstar_server
  src/server.cpp
  src/intake.cpp
  src/admission.cpp
  src/job_board.cpp
  src/workers.cpp
  src/robot.cpp
  src/footprint.cpp
  src/replies.cpp
  src/clients.cpp
  src/counters.cpp
  src/status.cpp
  src/map_store.cpp
  src/senders.cpp
  src/memory_ledger.cpp
  src/latency.cpp
  src/cpu_limits.cpp
  src/run_server.cpp)
add_library(rstar::server ALIAS rstar_server)
set_target_properties(rstar_server PROPERTIES EXPORT_NAME server OUTPUT_NAME rstar_server)
target_include_directories(rstar_server
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(rstar_server PUBLIC cxx_std_20)
# The public headers name no wire, DDS or spdlog type: everything is private.
target_link_libraries(rstar_server
  PRIVATE rstar_build_flags rstar::wire rstar::core Threads::Threads spdlog::spdlog CLI11::CLI11)
target_compile_definitions(rstar_server PRIVATE RSTAR_VERSION="${PROJECT_VERSION}")

# For the server's tests only: the private headers (job board, latency window, map store).
add_library(rstar_server_internal INTERFACE)
target_include_directories(rstar_server_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rstar_server_internal INTERFACE rstar_server rstar::wire rstar::core)

add_executable(rstar-server main.cpp)
target_link_libraries(rstar-server PRIVATE rstar_build_flags rstar_server)
if(RSTAR_SANITIZE MATCHES "thread")
  # Cyclone DDS is not built with TSan: the binary carries the same default suppressions as the
  # wire tests (races between two of Cyclone's own accesses; rstar's races are still reported).
  target_sources(rstar-server PRIVATE ${PROJECT_SOURCE_DIR}/tests/wire/tsan_suppressions.cpp)
endif()
install(TARGETS rstar-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
