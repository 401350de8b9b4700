# Multi-host tests: hosts made of network namespaces (tests/netns/hosts.hpp), a user-space link
# emulator standing in for netem (link_emulator.hpp), and the rstar binaries running in the hosts.
# They need root (CI runs as root): without it they skip outside CI and fail in it. Inside the
# namespaces DDS traffic stays on the namespaces' own bridge, so every test there uses domain 7;
# names of namespaces and files carry the test process's pid, so tests run in parallel.
add_library(rstar_netns STATIC hosts.cpp link_emulator.cpp)
target_include_directories(rstar_netns PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rstar_netns PUBLIC Threads::Threads PRIVATE rstar_build_flags)

function(rstar_add_netns_test name)
  rstar_add_test(${name} ${ARGN} HEAVY LIBS rstar_netns nlohmann_json::nlohmann_json)
  add_dependencies(${name} rstar-server rstar-client)
  target_compile_definitions(${name} PRIVATE
    RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>"
    RSTAR_CLIENT_BINARY="$<TARGET_FILE:rstar-client>")
  if(RSTAR_SANITIZE)
    target_compile_definitions(${name} PRIVATE RSTAR_SANITIZED)
  endif()
endfunction()

rstar_add_netns_test(netns_multihost_test test_multihost.cpp)
rstar_add_netns_test(netns_link_emulator_test test_link_emulator.cpp)
rstar_add_netns_test(netns_net_faults_test test_net_faults.cpp)
