#include "rstar/wire/dds.hpp"

#include <dds/dds.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

namespace rstar::wire::dds {
namespace {

static_assert(std::is_same_v<Handle, dds_entity_t>);
static_assert(kDefaultDomain == DDS_DOMAIN_DEFAULT);
static_assert(std::is_same_v<std::intptr_t, dds_attach_t>);
static_assert(sizeof(Guid) == sizeof(dds_guid_t));
static_assert(Error::kTimeout == DDS_RETCODE_TIMEOUT);
static_assert(Error::kNotAllowedBySecurity == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);

std::string error_text(std::int32_t code, std::string_view context) {
  std::string text(context);
  text += ": ";
  text += dds_strretcode(code);
  text += " (";
  text += std::to_string(code);
  text += ")";
  if (code == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    text += ": the DDS Security permissions document does not grant it";
  }
  return text;
}

dds_duration_t to_duration(std::chrono::nanoseconds d) {
  // nanoseconds::max() is DDS_INFINITY already; negative durations are the caller's error and
  // Cyclone rejects them.
  return static_cast<dds_duration_t>(d.count());
}

}  // namespace

Error::Error(std::int32_t code, std::string_view context)
    : std::runtime_error(error_text(code, context)), code_(code) {}

std::int32_t check(std::int32_t rc, std::string_view context) {
  if (rc < 0) throw Error(rc, context);
  return rc;
}

// ---- Entity -------------------------------------------------------------------------------------

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.release();
  }
  return *this;
}

void Entity::reset() noexcept {
  if (handle_ > 0) {
    // ALREADY_DELETED / BAD_PARAMETER when a parent was deleted first: nothing left to do.
    (void)dds_delete(handle_);
  }
  handle_ = 0;
}

Handle Entity::release() noexcept {
  return std::exchange(handle_, 0);
}

Guid Entity::guid() const {
  dds_guid_t g;
  check(dds_get_guid(handle_, &g), "dds_get_guid");
  Guid out;
  std::memcpy(out.data(), g.v, out.size());
  return out;
}

// ---- Qos ----------------------------------------------------------------------------------------

Qos::Qos() : qos_(dds_create_qos()) {}

Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos::Qos(const Qos& other) : qos_(dds_create_qos()) {
  check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos");
}

Qos& Qos::operator=(const Qos& other) {
  if (this != &other) check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos");
  return *this;
}

// A moved-from Qos gets a fresh empty policy set so it stays usable.
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, dds_create_qos())) {}

Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}

Qos& Qos::reliable(std::chrono::nanoseconds max_blocking_time) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, to_duration(max_blocking_time));
  return *this;
}

Qos& Qos::best_effort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}

Qos& Qos::keep_last(std::int32_t depth) {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

Qos& Qos::keep_all() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}

Qos& Qos::resource_limits(std::int32_t max_samples, std::int32_t max_instances,
                          std::int32_t max_samples_per_instance) {
  dds_qset_resource_limits(qos_, max_samples, max_instances, max_samples_per_instance);
  return *this;
}

Qos& Qos::volatile_durability() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}

Qos& Qos::transient_local() {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}

Qos& Qos::liveliness_automatic(std::chrono::nanoseconds lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, to_duration(lease));
  return *this;
}

Qos& Qos::liveliness_manual_by_participant(std::chrono::nanoseconds lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_MANUAL_BY_PARTICIPANT, to_duration(lease));
  return *this;
}

Qos& Qos::liveliness_manual_by_topic(std::chrono::nanoseconds lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_MANUAL_BY_TOPIC, to_duration(lease));
  return *this;
}

Qos& Qos::partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ptrs;
  ptrs.reserve(names.size());
  for (const auto& n : names)
    ptrs.push_back(n.c_str());
  dds_qset_partition(qos_, static_cast<std::uint32_t>(ptrs.size()), ptrs.data());
  return *this;
}

Qos& Qos::property(const std::string& name, const std::string& value) {
  dds_qset_prop(qos_, name.c_str(), value.c_str());
  return *this;
}

// ---- Entities -----------------------------------------------------------------------------------

Participant::Participant(std::uint32_t domain_id, const Qos& qos)
    : Entity(check(dds_create_participant(domain_id, qos.native(), nullptr),
                   "dds_create_participant")) {}

std::uint32_t Participant::domain_id() const {
  dds_domainid_t id = 0;
  check(dds_get_domainid(handle(), &id), "dds_get_domainid");
  return id;
}

Publisher::Publisher(const Participant& participant, const Qos& qos)
    : Entity(check(dds_create_publisher(participant.handle(), qos.native(), nullptr),
                   "dds_create_publisher")) {}

Subscriber::Subscriber(const Participant& participant, const Qos& qos)
    : Entity(check(dds_create_subscriber(participant.handle(), qos.native(), nullptr),
                   "dds_create_subscriber")) {}

GuardCondition::GuardCondition(const Participant& participant)
    : Entity(check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}

void GuardCondition::trigger() {
  check(dds_set_guardcondition(handle(), true), "dds_set_guardcondition");
}

void GuardCondition::clear() {
  check(dds_set_guardcondition(handle(), false), "dds_set_guardcondition");
}

bool GuardCondition::triggered() const {
  bool value = false;
  check(dds_read_guardcondition(handle(), &value), "dds_read_guardcondition");
  return value;
}

ReadCondition::ReadCondition(Handle reader)
    : Entity(check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition")) {}

WaitSet::WaitSet(const Participant& participant)
    : Entity(check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

void WaitSet::attach(const Entity& condition, std::intptr_t token) {
  check(dds_waitset_attach(handle(), condition.handle(), token), "dds_waitset_attach");
}

void WaitSet::detach(const Entity& condition) {
  check(dds_waitset_detach(handle(), condition.handle()), "dds_waitset_detach");
}

std::size_t WaitSet::wait(std::span<std::intptr_t> triggered, std::chrono::nanoseconds timeout) {
  const dds_return_t n =
      check(dds_waitset_wait(handle(), triggered.data(), triggered.size(), to_duration(timeout)),
            "dds_waitset_wait");
  // n counts every condition that holds, also those that did not fit.
  return std::min(static_cast<std::size_t>(n), triggered.size());
}

std::vector<std::intptr_t> WaitSet::wait(std::chrono::nanoseconds timeout) {
  // Room for every attached condition, so none that holds is left out.
  const dds_return_t attached =
      check(dds_waitset_get_entities(handle(), nullptr, 0), "dds_waitset_get_entities");
  std::vector<std::intptr_t> triggered(
      std::max<std::size_t>(1, static_cast<std::size_t>(attached)));
  triggered.resize(wait(triggered, timeout));
  return triggered;
}

}  // namespace rstar::wire::dds
