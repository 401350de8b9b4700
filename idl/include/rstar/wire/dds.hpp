#pragma once
// A small RAII layer over the Cyclone DDS C API, shaped like the ISO C++ DDS API: move-only
// handles whose destructors call dds_delete, a QoS builder, waitsets and guard conditions, and
// errors as exceptions. No Cyclone header is included here; typed topics, readers and writers are
// inside the wire library (endpoints.hpp is what the server and clients use).

#include <array>
#include <chrono>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct dds_qos;  // Cyclone's opaque QoS, dds_qos_t

namespace rstar::wire::dds {

/// A Cyclone entity handle (dds_entity_t).
using Handle = std::int32_t;
/// The domain of the configuration (CYCLONEDDS_URI), 0 unless it says otherwise.
inline constexpr std::uint32_t kDefaultDomain = 0xFFFF'FFFFu;
/// dds_guid_t.
using Guid = std::array<std::uint8_t, 16>;

/// A failed Cyclone call: the dds return code and what was being done.
class Error : public std::runtime_error {
 public:
  /// DDS_RETCODE_TIMEOUT: e.g. a reliable write whose readers do not keep up.
  static constexpr std::int32_t kTimeout = -10;
  /// DDS_RETCODE_NOT_ALLOWED_BY_SECURITY: DDS Security's permissions refuse the entity.
  static constexpr std::int32_t kNotAllowedBySecurity = -13;

  /// what() is "<context>: <dds_strretcode(code)> (<code>)".
  Error(std::int32_t code, std::string_view context);
  std::int32_t code() const noexcept { return code_; }

 private:
  std::int32_t code_;
};

/// rc when it is ≥ 0; throws Error otherwise.
std::int32_t check(std::int32_t rc, std::string_view context);

/// Owns one entity; deleting it deletes its children. Deleting an entity whose parent is gone
/// already is harmless, so owners may be destroyed in any order.
class Entity {
 public:
  Entity() = default;
  explicit Entity(Handle handle) noexcept : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  Handle handle() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  /// Deletes the entity now.
  void reset() noexcept;
  Handle release() noexcept;
  /// dds_get_guid: the entity's DDSI GUID (participants, readers, writers, topics).
  Guid guid() const;

 private:
  Handle handle_ = 0;
};

/// A QoS policy set. Policies not set fall back to the topic's, then to DDS's defaults.
class Qos {
 public:
  Qos();
  ~Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;

  Qos& reliable(std::chrono::nanoseconds max_blocking_time = std::chrono::milliseconds(100));
  Qos& best_effort();
  Qos& keep_last(std::int32_t depth);
  Qos& keep_all();
  /// -1 = unlimited.
  Qos& resource_limits(std::int32_t max_samples, std::int32_t max_instances = -1,
                       std::int32_t max_samples_per_instance = -1);
  Qos& volatile_durability();
  /// Late-joining readers receive the writer's history (its keep_last depth per instance).
  Qos& transient_local();
  Qos& liveliness_automatic(std::chrono::nanoseconds lease);
  Qos& liveliness_manual_by_participant(std::chrono::nanoseconds lease);
  Qos& liveliness_manual_by_topic(std::chrono::nanoseconds lease);
  /// Publisher / subscriber QoS. An empty list is the default partition "".
  Qos& partitions(const std::vector<std::string>& names);
  /// A participant property (name/value pair), e.g. DDS Security's "dds.sec.*" settings.
  Qos& property(const std::string& name, const std::string& value);

  const dds_qos* native() const noexcept { return qos_; }
  dds_qos* native() noexcept { return qos_; }

 private:
  dds_qos* qos_;
};

/// Entry to a domain. Honours CYCLONEDDS_URI (Cyclone reads it when the domain starts).
class Participant : public Entity {
 public:
  explicit Participant(std::uint32_t domain_id = kDefaultDomain, const Qos& qos = {});
  std::uint32_t domain_id() const;
};

/// Groups writers under a QoS, notably partitions.
class Publisher : public Entity {
 public:
  explicit Publisher(const Participant& participant, const Qos& qos = {});
};

/// Groups readers under a QoS, notably partitions.
class Subscriber : public Entity {
 public:
  explicit Subscriber(const Participant& participant, const Qos& qos = {});
};

/// A condition the application triggers, e.g. to wake a waiting thread for shutdown. Safe to
/// trigger from any thread.
class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);
  void trigger();
  /// Untriggers it (Entity::reset deletes it).
  void clear();
  bool triggered() const;
};

/// A reader's condition that holds while the reader has samples (any state).
class ReadCondition : public Entity {
 public:
  ReadCondition() = default;
  explicit ReadCondition(Handle reader);
};

/// Waits for any of the attached conditions (guard, read conditions, or entities with a status
/// mask). Entities must belong to the waitset's participant.
class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& participant);
  /// token is what wait() reports for this condition.
  void attach(const Entity& condition, std::intptr_t token);
  void detach(const Entity& condition);
  /// Blocks until a condition holds or the timeout passes. Fills `triggered` with the tokens of
  /// conditions that hold and returns how many it filled: 0 on timeout.
  std::size_t wait(std::span<std::intptr_t> triggered, std::chrono::nanoseconds timeout);
  /// As above, allocating.
  std::vector<std::intptr_t> wait(std::chrono::nanoseconds timeout);
};

}  // namespace rstar::wire::dds
