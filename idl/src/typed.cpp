#include "typed.hpp"

#include <array>

namespace rstar::wire::dds {
namespace {

std::chrono::steady_clock::time_point deadline_after(std::chrono::nanoseconds timeout) {
  const auto now = std::chrono::steady_clock::now();
  if (timeout >= std::chrono::steady_clock::time_point::max() - now) {
    return std::chrono::steady_clock::time_point::max();
  }
  return now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout);
}

}  // namespace

std::uint32_t matched_count(Handle entity, std::uint32_t status) {
  if (status == DDS_PUBLICATION_MATCHED_STATUS) {
    dds_publication_matched_status_t st;
    check(dds_get_publication_matched_status(entity, &st), "dds_get_publication_matched_status");
    return st.current_count;
  }
  dds_subscription_matched_status_t st;
  check(dds_get_subscription_matched_status(entity, &st), "dds_get_subscription_matched_status");
  return st.current_count;
}

bool wait_for_matched(Handle entity, std::uint32_t status, std::uint32_t count,
                      std::chrono::nanoseconds timeout) {
  const auto deadline = deadline_after(timeout);
  const dds_entity_t participant = check(dds_get_participant(entity), "dds_get_participant");
  const Entity waitset(check(dds_create_waitset(participant), "dds_create_waitset"));
  std::uint32_t mask = 0;
  check(dds_get_status_mask(entity, &mask), "dds_get_status_mask");
  check(dds_set_status_mask(entity, mask | status), "dds_set_status_mask");
  check(dds_waitset_attach(waitset.handle(), entity, 0), "dds_waitset_attach");
  std::array<dds_attach_t, 1> triggered{};
  for (;;) {
    // Reading the status clears its trigger, so a match after this read wakes the wait below.
    if (matched_count(entity, status) >= count) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now);
    check(dds_waitset_wait(waitset.handle(), triggered.data(), triggered.size(), left.count()),
          "dds_waitset_wait");
  }
}

}  // namespace rstar::wire::dds
