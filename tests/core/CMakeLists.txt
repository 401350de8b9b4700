rstar_add_test(rstar_core_tests
  test_grid.cpp
  test_search.cpp
  test_rstar.cpp
  test_bounds.cpp
  test_path_oracle.cpp)
target_sources(rstar_core_tests PRIVATE test_map_frame.cpp test_endpoints.cpp test_smoothing.cpp)
