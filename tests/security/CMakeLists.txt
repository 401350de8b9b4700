# DDS Security (issue 6): the development PKI made at test time by docker/security/make-dev-pki.sh,
# real Cyclone DDS with its security plugins. Domain 230 (the highest a governance document may
# name) for the secure tests; the wire capture runs in network namespaces of its own (230 secure,
# 231 plain), so nothing else is on its loopback.
set(RSTAR_SECURITY_TEST_DEFS
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>"
  RSTAR_CLIENT_BINARY="$<TARGET_FILE:rstar-client>"
  RSTAR_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/docker/security/make-dev-pki.sh")

rstar_add_test(security_test test_security.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar::client rstar::server rstar::wire nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(security_test rstar-server rstar-client)
target_compile_definitions(security_test PRIVATE ${RSTAR_SECURITY_TEST_DEFS})

rstar_add_test(security_capture_test test_capture.cpp HEAVY
  LIBS Threads::Threads)
add_dependencies(security_capture_test rstar-server rstar-client)
target_compile_definitions(security_capture_test PRIVATE ${RSTAR_SECURITY_TEST_DEFS})
