# Checks on the test suite itself: every DDS test has a domain of its own (test_domains.cpp).
rstar_add_test(tests_meta_test test_domains.cpp)
target_compile_definitions(tests_meta_test PRIVATE RSTAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# tests/check_skips.sh, which docker/dev.sh runs on every build's ctest JUnit file.
add_test(NAME tests_check_skips
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_skips_test.sh ${PROJECT_SOURCE_DIR}/tests/check_skips.sh)
