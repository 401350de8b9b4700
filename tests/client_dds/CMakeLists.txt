# rstar::client and rstar-client's DDS path against an in-process rstar::server, on real Cyclone DDS
# over loopback (CYCLONEDDS_URI is set by rstar_add_test); each test uses its own domain id
# (test_client 60..74, test_cli_dds 84 and 200..210, the consumer 219) and a partition unique
# to its process.
rstar_add_test(client_dds_test test_client.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar::client rstar::server Threads::Threads)
rstar_add_test(client_cli_dds_test test_cli_dds.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar_cli rstar::client rstar::server nlohmann_json::nlohmann_json Threads::Threads
    PkgConfig::STB)

# The installed package: cmake --install into a scratch prefix, then a project outside rstar
# configures, builds and runs against it (tests/consumer).
add_test(NAME rstar_consumer_builds_against_the_install
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${PROJECT_SOURCE_DIR}/tests/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DDOMAIN=219
    -P ${PROJECT_SOURCE_DIR}/tests/consumer/check_consumer.cmake)
set_tests_properties(rstar_consumer_builds_against_the_install PROPERTIES
  TIMEOUT 600
  RUN_SERIAL TRUE
  ENVIRONMENT_MODIFICATION
    "CYCLONEDDS_URI=set:file://${PROJECT_SOURCE_DIR}/idl/cyclonedds-loopback.xml")

# The front README's first plan, built like any client's program, and its test (domain 89).
add_executable(rstar_example_first_plan ${PROJECT_SOURCE_DIR}/client/examples/first_plan.cpp)
target_link_libraries(rstar_example_first_plan PRIVATE rstar_build_flags rstar::client)
if(RSTAR_SANITIZE MATCHES "thread")
  target_sources(rstar_example_first_plan PRIVATE ${PROJECT_SOURCE_DIR}/tests/wire/tsan_suppressions.cpp)
endif()
rstar_add_test(client_readme_example_test test_readme_example.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar::client rstar::server Threads::Threads)
add_dependencies(client_readme_example_test rstar_example_first_plan)
target_compile_definitions(client_readme_example_test PRIVATE
  RSTAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RSTAR_EXAMPLE_SOURCE="${PROJECT_SOURCE_DIR}/client/examples/first_plan.cpp"
  RSTAR_EXAMPLE="$<TARGET_FILE:rstar_example_first_plan>")
