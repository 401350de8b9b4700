#pragma once
// Typed topics, writers and readers over the idlc-generated C types. Private to the wire
// library (and its tests): the server and clients use the endpoints of endpoints.hpp instead.

#include <dds/dds.h>
#include <dds/ddsc/dds_loan_api.h>

#include <algorithm>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "rstar.h"
#include "rstar/wire/dds.hpp"

namespace rstar::wire::dds {

/// Maps a generated C type to its topic descriptor, so Topic<rstar_PlanRequest> just works.
template <class T>
struct TopicTraits;

#define RSTAR_WIRE_TOPIC_TYPE(T)                                            \
  template <>                                                               \
  struct TopicTraits<T> {                                                   \
    static const dds_topic_descriptor_t* descriptor() { return &T##_desc; } \
  }
RSTAR_WIRE_TOPIC_TYPE(rstar_PlanRequest);
RSTAR_WIRE_TOPIC_TYPE(rstar_PlanReply);
RSTAR_WIRE_TOPIC_TYPE(rstar_Cancel);
RSTAR_WIRE_TOPIC_TYPE(rstar_Map);
RSTAR_WIRE_TOPIC_TYPE(rstar_ServerStatus);
#undef RSTAR_WIRE_TOPIC_TYPE

template <class T>
concept TopicType = requires {
  { TopicTraits<T>::descriptor() } -> std::same_as<const dds_topic_descriptor_t*>;
};

/// Waits until `entity` (a reader or writer) has at least `count` matched peers.
/// `status` is DDS_PUBLICATION_MATCHED_STATUS or DDS_SUBSCRIPTION_MATCHED_STATUS.
bool wait_for_matched(Handle entity, std::uint32_t status, std::uint32_t count,
                      std::chrono::nanoseconds timeout);
/// The current number of matched peers of a reader or writer.
std::uint32_t matched_count(Handle entity, std::uint32_t status);

template <TopicType T>
class Topic : public Entity {
 public:
  Topic(const Participant& participant, const std::string& name, const Qos& qos = {})
      : Entity(create(participant, name, qos)) {}

 private:
  static Handle create(const Participant& participant, const std::string& name, const Qos& qos) {
    const dds_entity_t h = dds_create_topic(participant.handle(), TopicTraits<T>::descriptor(),
                                            name.c_str(), qos.native(), nullptr);
    if (h < 0) throw Error(h, "dds_create_topic '" + name + "'");
    return h;
  }
};

template <TopicType T>
class Writer : public Entity {
 public:
  /// parent: a Participant or a Publisher.
  Writer(const Entity& parent, const Topic<T>& topic, const Qos& qos = {})
      : Entity(check(dds_create_writer(parent.handle(), topic.handle(), qos.native(), nullptr),
                     "dds_create_writer")) {}

  void write(const T& sample) { check(dds_write(handle(), &sample), "dds_write"); }
  void write(const T& sample, std::int64_t source_time_ns) {
    check(dds_write_ts(handle(), &sample, source_time_ns), "dds_write_ts");
  }

  /// True when dds_loan_sample can lend a sample: Cyclone 0.10 lends only with shared memory
  /// (iceoryx) configured and a fixed-size type.
  bool loan_available() const { return dds_is_loan_available(handle()); }

  /// Writes a sample that `fill` fills in place: a sample lent by the writer (dds_loan_sample)
  /// when loan_available(), which saves a copy for large fixed-size samples; otherwise a
  /// zeroed local sample. Buffers `fill` allocates with dds_alloc and _release set are freed
  /// after the write; borrowed ones (_release false) are left alone.
  template <std::invocable<T&> Fill>
  void write_loaned(Fill&& fill) {
    if (loan_available()) {
      void* loaned = nullptr;
      check(dds_loan_sample(handle(), &loaned), "dds_loan_sample");
      try {
        std::memset(loaned, 0, sizeof(T));
        std::forward<Fill>(fill)(*static_cast<T*>(loaned));
      } catch (...) {
        (void)dds_return_loan(handle(), &loaned, 1);
        throw;
      }
      check(dds_write(handle(), loaned), "dds_write (loaned)");  // the write takes the loan
      return;
    }
    T sample{};
    struct Free {
      T* s;
      ~Free() { dds_sample_free(s, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS); }
    } free_contents{&sample};
    std::forward<Fill>(fill)(sample);
    write(sample);
  }

  /// Keyed topics: the instance with the sample's key is gone (readers see NOT_ALIVE_DISPOSED).
  void dispose(const T& key) { check(dds_dispose(handle(), &key), "dds_dispose"); }
  /// Keyed topics: this writer stops updating the instance.
  void unregister(const T& key) {
    check(dds_unregister_instance(handle(), &key), "dds_unregister_instance");
  }

  std::uint32_t matched() const { return matched_count(handle(), DDS_PUBLICATION_MATCHED_STATUS); }
  bool wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    return wait_for_matched(handle(), DDS_PUBLICATION_MATCHED_STATUS, count, timeout);
  }
  /// Reliable writers: waits until every reader matched now has acknowledged everything written
  /// so far; false on timeout.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const {
    const auto ns = std::max<std::int64_t>(0, timeout.count());  // Cyclone refuses a negative one
    const dds_return_t rc = dds_wait_for_acks(handle(), static_cast<dds_duration_t>(ns));
    if (rc == DDS_RETCODE_TIMEOUT) return false;
    check(rc, "dds_wait_for_acks");
    return true;
  }
};

/// Samples lent by a reader, returned to it when this goes away (so it must not outlive the
/// reader).
template <TopicType T>
class Loan {
 public:
  Loan() = default;
  Loan(Handle reader, std::size_t max) : reader_(reader), ptrs_(max, nullptr), infos_(max) {
    if (max == 0) return;
    // A null first pointer asks Cyclone to lend its own buffers.
    const dds_return_t n =
        dds_take(reader, ptrs_.data(), infos_.data(), max, static_cast<uint32_t>(max));
    count_ = static_cast<std::size_t>(check(n, "dds_take"));
  }
  ~Loan() { give_back(); }
  Loan(Loan&& other) noexcept
      : reader_(other.reader_),
        ptrs_(std::move(other.ptrs_)),
        infos_(std::move(other.infos_)),
        count_(std::exchange(other.count_, 0)) {}
  Loan& operator=(Loan&& other) noexcept {
    if (this != &other) {
      give_back();
      reader_ = other.reader_;
      ptrs_ = std::move(other.ptrs_);
      infos_ = std::move(other.infos_);
      count_ = std::exchange(other.count_, 0);
    }
    return *this;
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const T& operator[](std::size_t i) const { return *static_cast<const T*>(ptrs_[i]); }
  const dds_sample_info_t& info(std::size_t i) const { return infos_[i]; }
  /// False for samples that only carry an instance state change (then only key fields are set).
  bool valid(std::size_t i) const { return infos_[i].valid_data; }

 private:
  void give_back() noexcept {
    if (count_ > 0) (void)dds_return_loan(reader_, ptrs_.data(), static_cast<int32_t>(count_));
    count_ = 0;
  }

  Handle reader_ = 0;
  std::vector<void*> ptrs_;
  std::vector<dds_sample_info_t> infos_;
  std::size_t count_ = 0;
};

template <TopicType T>
class Reader : public Entity {
 public:
  /// parent: a Participant or a Subscriber.
  Reader(const Entity& parent, const Topic<T>& topic, const Qos& qos = {})
      : Entity(check(dds_create_reader(parent.handle(), topic.handle(), qos.native(), nullptr),
                     "dds_create_reader")),
        condition_(handle()) {}

  /// Takes up to `max` samples, lent until the Loan goes away.
  Loan<T> take(std::size_t max = 32) { return Loan<T>(handle(), max); }

  /// Holds while the reader has samples; attach it to a WaitSet.
  const ReadCondition& condition() const { return condition_; }

  using DataAvailableFn = void (*)(dds_entity_t, void*);
  using MatchedFn = void (*)(dds_entity_t, dds_subscription_matched_status_t, void*);

  /// Sets the reader's listener, replacing any set before: on_data(reader, arg) from Cyclone's
  /// receive thread when samples arrive, on_matched(reader, status, arg) from its discovery
  /// thread when a writer matches or leaves; either may be nullptr, both nullptr removes the
  /// listener. Cyclone waits for a callback in progress before this returns and before the
  /// reader is deleted.
  void set_listener(DataAvailableFn on_data, MatchedFn on_matched, void* arg) {
    if (on_data == nullptr && on_matched == nullptr) {
      check(dds_set_listener(handle(), nullptr), "dds_set_listener");
      return;
    }
    dds_listener_t* listener = dds_create_listener(arg);
    if (listener == nullptr) throw Error(DDS_RETCODE_OUT_OF_RESOURCES, "dds_create_listener");
    if (on_data != nullptr) dds_lset_data_available(listener, on_data);
    if (on_matched != nullptr) dds_lset_subscription_matched(listener, on_matched);
    const dds_return_t rc = dds_set_listener(handle(), listener);
    dds_delete_listener(listener);  // the reader keeps its own copy
    check(rc, "dds_set_listener");
  }

  std::uint32_t matched() const { return matched_count(handle(), DDS_SUBSCRIPTION_MATCHED_STATUS); }
  bool wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    return wait_for_matched(handle(), DDS_SUBSCRIPTION_MATCHED_STATUS, count, timeout);
  }

 private:
  ReadCondition condition_;
};

}  // namespace rstar::wire::dds
