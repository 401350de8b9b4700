#pragma once
// Planning outcomes. A planning outcome is a status in the result, never an exception.

#include <cstdint>
#include <optional>
#include <string_view>

namespace rstar::core {

enum class Status : std::uint8_t {
  ok,
  no_path,
  start_invalid,
  goal_invalid,
  timeout,
  cancelled,
  invalid_params,
};

/// The spelling used in CSV, JSON and logs: "ok", "no_path", "start_invalid", ...
std::string_view to_string(Status s);
std::optional<Status> parse_status(std::string_view s);

}  // namespace rstar::core
