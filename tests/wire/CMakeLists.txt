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

# A client built against rstar.idl as it was before issue 16 (old_idl/rstar_v1.idl, frozen) against
# today's rstar-server binary (domain 216). It links the snapshot's generated C and ddsc only, not
# rstar's wire library, whose rstar_PlanRequest and descriptors have the same names; rstar::core
# (no DDS types) comes with the test support and plans the same requests in-process. The generated
# C is compiled without the project's warning flags, as idl/ does.
idlc_generate(TARGET wire_old_idl_c FILES old_idl/rstar_v1.idl)
add_library(wire_old_idl_objects OBJECT ${CMAKE_CURRENT_BINARY_DIR}/rstar_v1.c)
target_link_libraries(wire_old_idl_objects PRIVATE CycloneDDS::ddsc)
add_dependencies(wire_old_idl_objects wire_old_idl_c_generate)
rstar_add_test(wire_old_client_test test_old_client.cpp tsan_suppressions.cpp
  LIBS wire_old_idl_objects CycloneDDS::ddsc)
target_include_directories(wire_old_client_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(wire_old_client_test wire_old_idl_c_generate rstar-server)
target_compile_definitions(wire_old_client_test PRIVATE
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")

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
