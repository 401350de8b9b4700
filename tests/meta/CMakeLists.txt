# Checks on the test suite itself: every DDS test has a domain of its own (test_domains.cpp).
rstar_add_test(tests_meta_test test_domains.cpp)
target_compile_definitions(tests_meta_test PRIVATE RSTAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
