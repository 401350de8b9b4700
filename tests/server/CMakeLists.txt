# The server's tests. The DDS ones run on real Cyclone DDS over loopback (CYCLONEDDS_URI is set by
# rstar_add_test); each test uses its own domain id (140..187) and a partition unique to its
# process.
rstar_add_test(server_units_test test_units.cpp
  LIBS rstar_server_internal GTest::gmock Threads::Threads)
rstar_add_test(server_test test_server.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar::server rstar::wire GTest::gmock Threads::Threads)
# Robot-ready requests (issue 16) over DDS and in-process through the server's robot part
# (domains 76..83, 85..88).
rstar_add_test(server_robot_test test_robot.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar_server_internal GTest::gmock Threads::Threads)
rstar_add_test(server_binary_test test_binary.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar::server rstar::wire GTest::gmock Threads::Threads)
add_dependencies(server_binary_test rstar-server)
target_compile_definitions(server_binary_test PRIVATE
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")

# 100,000 hostile requests against the binary while a well-behaved client plans (domain 170), and
# a client that stops taking its replies (171).
rstar_add_test(server_flood_test test_flood.cpp ../wire/tsan_suppressions.cpp HEAVY
  LIBS rstar::server rstar::wire GTest::gmock Threads::Threads)
add_dependencies(server_flood_test rstar-server)
target_compile_definitions(server_flood_test PRIVATE
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")
if(RSTAR_SANITIZE)
  target_compile_definitions(server_flood_test PRIVATE RSTAR_SANITIZED)
endif()
# The flood tests' second client, a process of its own (domain 171).
add_executable(flood_peer flood_peer.cpp ../wire/tsan_suppressions.cpp)
target_link_libraries(flood_peer PRIVATE rstar_build_flags rstar::wire)
add_dependencies(server_flood_test flood_peer)
target_compile_definitions(server_flood_test PRIVATE RSTAR_FLOOD_PEER="$<TARGET_FILE:flood_peer>")

# Raw garbage CDR on the request topic at volume against the binary (domain 175).
rstar_add_test(server_garbage_test test_garbage.cpp ../wire/tsan_suppressions.cpp HEAVY
  LIBS rstar::server rstar_wire_internal GTest::gmock Threads::Threads)
add_dependencies(server_garbage_test rstar-server)
target_compile_definitions(server_garbage_test PRIVATE
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")
if(RSTAR_SANITIZE)
  target_compile_definitions(server_garbage_test PRIVATE RSTAR_SANITIZED)
endif()

# A request acts only for its sender (issue 14): attacks by a separate attacker process
# (attacker.cpp: the generated C types and Cyclone's C API) on a server in the test's process
# (domains 180..185). HEAVY: the exhausting request plans a 4096² grid for 3 s and its RSS is
# judged a second after, the budget test queues 1000² inline grids, the attackers flood.
add_executable(trust_attacker attacker.cpp ../wire/tsan_suppressions.cpp)
target_link_libraries(trust_attacker PRIVATE rstar_build_flags rstar_wire_internal)
rstar_add_test(server_trust_test test_trust.cpp ../wire/tsan_suppressions.cpp HEAVY
  LIBS rstar::server rstar::client rstar::wire Threads::Threads)
add_dependencies(server_trust_test trust_attacker rstar-server)
target_compile_definitions(server_trust_test PRIVATE RSTAR_ATTACKER="$<TARGET_FILE:trust_attacker>"
  RSTAR_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/docker/security/make-dev-pki.sh"
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")
if(RSTAR_SANITIZE)
  target_compile_definitions(server_trust_test PRIVATE RSTAR_SANITIZED)
endif()
