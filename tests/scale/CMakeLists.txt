# Scale-out: several real rstar-server processes on loopback, rstar::client choosing among them,
# failover after kill -9 (and its lost / server_lost ends), and a killed client leaving nothing
# behind. Domains 228, 213, 176..179, 189, 190.
rstar_add_test(scale_test test_scale.cpp ../wire/tsan_suppressions.cpp HEAVY
  LIBS rstar::client rstar::load Threads::Threads)
add_dependencies(scale_test rstar-server rstar-client)
target_compile_definitions(scale_test PRIVATE
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>"
  RSTAR_CLIENT_BINARY="$<TARGET_FILE:rstar-client>"
  RSTAR_SHORT_LEASE_CONFIG="${PROJECT_SOURCE_DIR}/tests/scale/cyclonedds-short-lease.xml")
if(RSTAR_SANITIZE)
  target_compile_definitions(scale_test PRIVATE RSTAR_SANITIZED)
endif()
