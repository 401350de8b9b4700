rstar_add_test(rstar_core_tests
  test_grid.cpp
  test_search.cpp
  test_rstar.cpp
  test_bounds.cpp
  test_path_oracle.cpp
  test_costmap.cpp
  test_cell_costs_search.cpp)
