rstar_add_test(rstar_cli_tests
  test_cli.cpp
  test_picture.cpp
  LIBS rstar_cli nlohmann_json::nlohmann_json PkgConfig::STB)
