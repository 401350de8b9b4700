#include "rstar/wire/messages.hpp"

#include <array>

namespace rstar::wire {
namespace {

constexpr std::array<std::string_view, 14> kStatusNames = {"ok",
                                                           "no_path",
                                                           "start_invalid",
                                                           "goal_invalid",
                                                           "timeout",
                                                           "cancelled",
                                                           "invalid_params",
                                                           "busy",
                                                           "shutting_down",
                                                           "unknown_map",
                                                           "grid_too_large",
                                                           "malformed",
                                                           "internal",
                                                           "forbidden"};

// core::Status and the first seven StatusCodes agree value for value.
static_assert(static_cast<int>(core::Status::ok) == static_cast<int>(StatusCode::ok));
static_assert(static_cast<int>(core::Status::no_path) == static_cast<int>(StatusCode::no_path));
static_assert(static_cast<int>(core::Status::start_invalid) ==
              static_cast<int>(StatusCode::start_invalid));
static_assert(static_cast<int>(core::Status::goal_invalid) ==
              static_cast<int>(StatusCode::goal_invalid));
static_assert(static_cast<int>(core::Status::timeout) == static_cast<int>(StatusCode::timeout));
static_assert(static_cast<int>(core::Status::cancelled) == static_cast<int>(StatusCode::cancelled));
static_assert(static_cast<int>(core::Status::invalid_params) ==
              static_cast<int>(StatusCode::invalid_params));

}  // namespace

std::string to_hex(const Guid& guid) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * guid.size());
  for (const std::uint8_t b : guid) {
    out.push_back(kDigits[b >> 4]);
    out.push_back(kDigits[b & 0xF]);
  }
  return out;
}

std::string_view to_string(StatusCode code) {
  const auto i = static_cast<std::size_t>(code);
  return i < kStatusNames.size() ? kStatusNames[i] : std::string_view("unknown");
}

bool is_retryable(StatusCode code) {
  return code == StatusCode::busy || code == StatusCode::shutting_down;
}

StatusCode to_wire(core::Status status) {
  return static_cast<StatusCode>(status);
}

std::optional<core::Status> to_core(StatusCode code) {
  if (static_cast<int>(code) > static_cast<int>(StatusCode::invalid_params)) return std::nullopt;
  return static_cast<core::Status>(code);
}

}  // namespace rstar::wire
