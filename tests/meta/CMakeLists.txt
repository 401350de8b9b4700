# Checks on the test suite itself: every DDS test has a domain of its own (test_domains.cpp).
rstar_add_test(tests_meta_test test_domains.cpp)
target_compile_definitions(tests_meta_test PRIVATE RSTAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# GCC 12 warns inside libstdc++'s <regex> (std::function members of its NFA states "may be used
# uninitialized") at -O2 with -fsanitize=address: a false positive in the library's code, not
# this file's, which -Werror would turn into a failed sanitizer build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(tests_meta_test PRIVATE -Wno-maybe-uninitialized)
endif()

# tests/check_skips.sh, which docker/dev.sh runs on every build's ctest JUnit file.
add_test(NAME tests_check_skips
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_skips_test.sh ${PROJECT_SOURCE_DIR}/tests/check_skips.sh)
