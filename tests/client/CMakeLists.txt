rstar_add_test(rstar_cli_tests
  test_cli.cpp
  LIBS rstar_cli nlohmann_json::nlohmann_json)
