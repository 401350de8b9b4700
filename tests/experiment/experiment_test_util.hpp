#pragma once
// Helpers of the experiment command's tests (test_experiment.cpp, test_remote.cpp).

#include <unistd.h>

#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace rstar::test {

/// A fresh, empty folder of this process (ctest runs the tests of a file in parallel processes):
/// rstar_experiment_NAME_PID under the temporary folder.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rstar_experiment_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The Moving AI street maps folder the city grids need; empty when RSTAR_MAPS_DIR is not set.
inline std::string street_maps() {
  const auto maps = maps_dir();
  return maps ? (*maps / "movingai" / "street").string() : std::string();
}

}  // namespace rstar::test
