# The wire layer's tests. The DDS ones run on real Cyclone DDS over loopback (CYCLONEDDS_URI is
# set by rstar_add_test); each test uses its own domain id and a partition unique to its process.
rstar_add_test(wire_convert_test test_convert.cpp LIBS rstar_wire_internal GTest::gmock)
rstar_add_test(wire_dds_test test_dds.cpp tsan_suppressions.cpp
  LIBS rstar_wire_internal GTest::gmock Threads::Threads)
rstar_add_test(wire_truncated_test test_truncated.cpp tsan_suppressions.cpp
  LIBS rstar_wire_internal Threads::Threads)
rstar_add_test(wire_endpoints_test test_endpoints.cpp tsan_suppressions.cpp
  LIBS rstar::wire GTest::gmock Threads::Threads)

# The other process of the cross-process test.
add_executable(wire_echo_peer echo_peer.cpp tsan_suppressions.cpp)
target_link_libraries(wire_echo_peer PRIVATE rstar_build_flags rstar::wire)
add_dependencies(wire_endpoints_test wire_echo_peer)
target_compile_definitions(wire_endpoints_test PRIVATE
  RSTAR_WIRE_ECHO_PEER="$<TARGET_FILE:wire_echo_peer>")

# Not on DDS: the allocator set-up the server and client programs make for inline grids.
rstar_add_test(wire_allocator_test test_allocator.cpp LIBS rstar::wire)

# A TSan build only: a deliberate race in a listener callback must be reported (the suppressions
# must not hide races in rstar's code on Cyclone's threads). Domain 117.
if(RSTAR_SANITIZE MATCHES "thread")
  add_executable(wire_tsan_canary tsan_canary.cpp tsan_suppressions.cpp)
  target_link_libraries(wire_tsan_canary PRIVATE rstar_build_flags rstar::wire)
  rstar_add_test(wire_tsan_canary_test test_tsan_canary.cpp tsan_suppressions.cpp)
  add_dependencies(wire_tsan_canary_test wire_tsan_canary)
  target_compile_definitions(wire_tsan_canary_test PRIVATE
    RSTAR_TSAN_CANARY="$<TARGET_FILE:wire_tsan_canary>")
endif()
