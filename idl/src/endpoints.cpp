#include "rstar/wire/endpoints.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "c_convert.hpp"
#include "typed.hpp"

namespace rstar::wire {

namespace qos {
using namespace std::chrono_literals;

dds::Qos plan_request() {
  return std::move(dds::Qos().reliable(1s).keep_all().volatile_durability().resource_limits(32));
}
dds::Qos plan_reply() {
  return std::move(dds::Qos().reliable(1s).keep_all().volatile_durability().resource_limits(32));
}
dds::Qos cancel() {
  return std::move(dds::Qos().reliable().keep_all().volatile_durability().resource_limits(64));
}
dds::Qos map() {
  return std::move(dds::Qos().reliable().transient_local().keep_last(1).resource_limits(64, 64, 1));
}
dds::Qos server_status() {
  return std::move(dds::Qos().reliable().transient_local().keep_last(1).liveliness_automatic(
      kServerStatusLease));
}
}  // namespace qos

namespace {

/// The instance handles of what `entity` is matched with now, from `list`
/// (dds_get_matched_publications or dds_get_matched_subscriptions).
std::vector<dds_instance_handle_t> matched_handles(
    dds_entity_t entity, dds_return_t (*list)(dds_entity_t, dds_instance_handle_t*, size_t),
    const char* what) {
  std::vector<dds_instance_handle_t> handles(16);
  for (;;) {
    const dds_return_t n = dds::check(list(entity, handles.data(), handles.size()), what);
    const bool fitted = static_cast<std::size_t>(n) <= handles.size();
    handles.resize(static_cast<std::size_t>(n));
    if (fitted) return handles;  // else more than fitted: ask again with room
  }
}

/// Each message's C type, topic and default QoS.
template <class Msg>
struct WireOf;
template <>
struct WireOf<PlanRequestMsg> {
  using C = rstar_PlanRequest;
  static constexpr const char* kTopic = kPlanRequestTopic;
  static constexpr bool kKeyed = false;
  static dds::Qos qos() { return qos::plan_request(); }
};
template <>
struct WireOf<PlanReplyMsg> {
  using C = rstar_PlanReply;
  static constexpr const char* kTopic = kPlanReplyTopic;
  static constexpr bool kKeyed = false;
  static dds::Qos qos() { return qos::plan_reply(); }
};
template <>
struct WireOf<CancelMsg> {
  using C = rstar_Cancel;
  static constexpr const char* kTopic = kCancelTopic;
  static constexpr bool kKeyed = false;
  static dds::Qos qos() { return qos::cancel(); }
};
template <>
struct WireOf<MapMsg> {
  using C = rstar_Map;
  static constexpr const char* kTopic = kMapTopic;
  static constexpr bool kKeyed = true;
  static dds::Qos qos() { return qos::map(); }
};
template <>
struct WireOf<ServerStatusMsg> {
  using C = rstar_ServerStatus;
  static constexpr const char* kTopic = kServerStatusTopic;
  static constexpr bool kKeyed = true;
  static dds::Qos qos() { return qos::server_status(); }
};

template <class C>
concept HasClientId = requires(const C& c) {
  c.client_id;
};

/// The parent of an endpoint: its own publisher / subscriber when it has partitions.
const dds::Entity& parent_of(const dds::Entity& own, const dds::Participant& participant) {
  return own ? own : participant;
}

}  // namespace

// ---- WriterOf
// ------------------------------------------------------------------------------------

template <class Msg>
struct WriterOf<Msg>::Impl {
  using C = typename WireOf<Msg>::C;

  Impl(const dds::Participant& participant, const EndpointOptions& options)
      : topic(participant, WireOf<Msg>::kTopic, WireOf<Msg>::qos()),
        publisher(options.partitions.empty()
                      ? dds::Entity()
                      : dds::Publisher(participant, dds::Qos().partitions(options.partitions))),
        writer(parent_of(publisher, participant), topic,
               options.qos ? *options.qos : WireOf<Msg>::qos()),
        guid(writer.guid()) {}

  /// The C sample of msg, borrowing msg's buffers.
  void fill(const Msg& msg, C& sample) const {
    to_c(msg, sample);
    if constexpr (std::is_same_v<Msg, PlanRequestMsg>) {
      if (std::all_of(msg.client_id.begin(), msg.client_id.end(), [](auto b) { return b == 0; })) {
        std::memcpy(sample.client_id, guid.data(), guid.size());
      }
    }
  }

  dds::Topic<C> topic;
  dds::Entity publisher;
  dds::Writer<C> writer;
  Guid guid;
};

template <class Msg>
WriterOf<Msg>::WriterOf(const dds::Participant& participant, const EndpointOptions& options)
    : impl_(std::make_unique<Impl>(participant, options)) {}
template <class Msg>
WriterOf<Msg>::~WriterOf() = default;
template <class Msg>
WriterOf<Msg>::WriterOf(WriterOf&&) noexcept = default;
template <class Msg>
WriterOf<Msg>& WriterOf<Msg>::operator=(WriterOf&&) noexcept = default;

template <class Msg>
void WriterOf<Msg>::write(const Msg& msg) {
  // No loan: Cyclone 0.10 lends samples only for fixed-size types over shared memory, and these
  // have sequences. The sample borrows the message's buffers instead, so nothing large is copied
  // before serialisation.
  typename Impl::C sample{};
  impl_->fill(msg, sample);
  impl_->writer.write(sample);
}

template <class Msg>
void WriterOf<Msg>::dispose(const Msg& key) {
  if constexpr (!WireOf<Msg>::kKeyed) {
    throw std::logic_error(std::string("dispose on the keyless topic ") + WireOf<Msg>::kTopic);
  } else {
    typename Impl::C sample{};
    impl_->fill(key, sample);
    impl_->writer.dispose(sample);
  }
}

template <class Msg>
void WriterOf<Msg>::unregister(const Msg& key) {
  if constexpr (!WireOf<Msg>::kKeyed) {
    throw std::logic_error(std::string("unregister on the keyless topic ") + WireOf<Msg>::kTopic);
  } else {
    typename Impl::C sample{};
    impl_->fill(key, sample);
    impl_->writer.unregister(sample);
  }
}

template <class Msg>
Guid WriterOf<Msg>::guid() const {
  return impl_->guid;
}

template <class Msg>
std::uint32_t WriterOf<Msg>::matched() const {
  return impl_->writer.matched();
}

template <class Msg>
bool WriterOf<Msg>::wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
  return impl_->writer.wait_for_readers(count, timeout);
}

template <class Msg>
bool WriterOf<Msg>::wait_for_acks(std::chrono::nanoseconds timeout) const {
  return impl_->writer.wait_for_acks(timeout);
}

template <class Msg>
std::vector<Guid> WriterOf<Msg>::matched_reader_guids() const {
  const std::vector<dds_instance_handle_t> handles = matched_handles(
      impl_->writer.handle(), dds_get_matched_subscriptions, "dds_get_matched_subscriptions");
  std::vector<Guid> out;
  out.reserve(handles.size());
  for (const dds_instance_handle_t h : handles) {
    // A reader that left since the list was made has no data: skipped.
    dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(impl_->writer.handle(), h);
    if (e == nullptr) continue;
    Guid g{};
    static_assert(sizeof(g) == sizeof(e->key.v));
    std::memcpy(g.data(), e->key.v, g.size());
    dds_builtintopic_free_endpoint(e);
    out.push_back(g);
  }
  return out;
}

// ---- ReaderOf
// ------------------------------------------------------------------------------------

template <class Msg>
struct ReaderOf<Msg>::Impl {
  using C = typename WireOf<Msg>::C;

  Impl(const dds::Participant& participant, const EndpointOptions& options)
      : client_id(options.client_id),
        topic(make_topic(participant, client_id)),
        subscriber(options.partitions.empty()
                       ? dds::Entity()
                       : dds::Subscriber(participant, dds::Qos().partitions(options.partitions))),
        reader(parent_of(subscriber, participant), topic,
               options.qos ? *options.qos : WireOf<Msg>::qos()) {}

  /// The reader's own topic entity, with the client-id filter set before the reader exists (as
  /// Cyclone requires). `id` lives in this Impl, which never moves.
  static dds::Topic<C> make_topic(const dds::Participant& participant,
                                  const std::optional<Guid>& id) {
    dds::Topic<C> topic(participant, WireOf<Msg>::kTopic, WireOf<Msg>::qos());
    if constexpr (HasClientId<C> && !std::is_same_v<Msg, PlanRequestMsg>) {
      if (id) {
        dds::check(
            dds_set_topic_filter_and_arg(topic.handle(), &matches_client, const_cast<Guid*>(&*id)),
            "dds_set_topic_filter_and_arg");
      }
    }
    return topic;
  }

  static bool matches_client(const void* sample, void* arg) {
    if constexpr (HasClientId<C>) {
      return std::memcmp(static_cast<const C*>(sample)->client_id, arg, sizeof(Guid)) == 0;
    } else {
      return true;
    }
  }

  /// A writer matched: its GUID, asked for while discovery still lists it, goes to on_matched.
  static void subscription_matched(dds_entity_t reader, dds_subscription_matched_status_t status,
                                   void* arg) noexcept {
    try {
      if (status.current_count_change <= 0) return;  // a writer left
      auto* self = static_cast<Impl*>(arg);
      dds_builtintopic_endpoint_t* e =
          dds_get_matched_publication_data(reader, status.last_publication_handle);
      if (e == nullptr) return;  // it left again already; a sample of it is asked for per take
      MatchedWriter w{status.last_publication_handle, {}};
      static_assert(sizeof(w.guid) == sizeof(e->key.v));
      std::memcpy(w.guid.data(), e->key.v, w.guid.size());
      dds_builtintopic_free_endpoint(e);
      self->on_matched(w);
    } catch (...) {
      // Nothing may cross into Cyclone's discovery thread.
    }
  }

  /// Installs the callbacks set now (replacing the reader's listener as one).
  void apply_listener() {
    reader.set_listener(on_data ? &Impl::data_available : nullptr,
                        on_matched ? &Impl::subscription_matched : nullptr, this);
  }

  static void data_available(dds_entity_t /*reader*/, void* arg) noexcept {
    try {
      static_cast<Impl*>(arg)->on_data();
    } catch (...) {
      // Nothing may cross into Cyclone's receive thread; the next take() sees the samples.
    }
  }

  std::optional<Guid> client_id;
  dds::Topic<C> topic;
  dds::Entity subscriber;
  /// Declared before the reader, so that they outlive the reader's listener.
  std::function<void()> on_data;
  std::function<void(const MatchedWriter&)> on_matched;
  dds::Reader<C> reader;
};

template <class Msg>
ReaderOf<Msg>::ReaderOf(const dds::Participant& participant, const EndpointOptions& options)
    : impl_(std::make_unique<Impl>(participant, options)) {}
template <class Msg>
ReaderOf<Msg>::~ReaderOf() = default;
template <class Msg>
ReaderOf<Msg>::ReaderOf(ReaderOf&&) noexcept = default;
template <class Msg>
ReaderOf<Msg>& ReaderOf<Msg>::operator=(ReaderOf&&) noexcept = default;

template <class Msg>
std::size_t ReaderOf<Msg>::take(std::vector<Received<Msg>>& out, std::size_t max) {
  const auto loan = impl_->reader.take(max);
  std::size_t added = 0;
  for (std::size_t i = 0; i < loan.size(); ++i) {
    const dds_sample_info_t& info = loan.info(i);
    // Keyless topics: an invalid sample only says that a writer left; nothing to report.
    if (!info.valid_data && !WireOf<Msg>::kKeyed) continue;
    Received<Msg>& r = out.emplace_back();
    ++added;
    r.source_time_ns = info.source_timestamp;
    r.publication = info.publication_handle;
    r.alive = !WireOf<Msg>::kKeyed || info.instance_state == DDS_IST_ALIVE;
    const Validation v = from_c(loan[i], r.msg);
    // An invalid sample has only its key set; the rest reads as zero, which is not a problem.
    if (info.valid_data) r.problem = v;
  }
  return added;
}

template <class Msg>
const dds::Entity& ReaderOf<Msg>::condition() const {
  return impl_->reader.condition();
}

template <class Msg>
void ReaderOf<Msg>::set_listener(std::function<void()> on_data) {
  // Removed first, so that no callback runs while the function is replaced.
  impl_->reader.set_listener(nullptr, nullptr, nullptr);
  impl_->on_data = std::move(on_data);
  impl_->apply_listener();
}

template <class Msg>
void ReaderOf<Msg>::clear_listener() {
  impl_->reader.set_listener(nullptr, nullptr, nullptr);
  impl_->on_data = nullptr;
  impl_->apply_listener();
}

template <class Msg>
void ReaderOf<Msg>::set_match_listener(std::function<void(const MatchedWriter&)> on_matched) {
  impl_->reader.set_listener(nullptr, nullptr, nullptr);
  impl_->on_matched = std::move(on_matched);
  impl_->apply_listener();
}

template <class Msg>
std::uint32_t ReaderOf<Msg>::matched() const {
  return impl_->reader.matched();
}

template <class Msg>
std::vector<std::uint64_t> ReaderOf<Msg>::matched_writers() const {
  const std::vector<dds_instance_handle_t> handles = matched_handles(
      impl_->reader.handle(), dds_get_matched_publications, "dds_get_matched_publications");
  return {handles.begin(), handles.end()};
}

template <class Msg>
std::vector<MatchedWriter> ReaderOf<Msg>::matched_writer_guids() const {
  const std::vector<dds_instance_handle_t> handles = matched_handles(
      impl_->reader.handle(), dds_get_matched_publications, "dds_get_matched_publications");
  std::vector<MatchedWriter> out;
  out.reserve(handles.size());
  for (const dds_instance_handle_t h : handles) {
    // A writer that left since the list was made has no data: skipped.
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(impl_->reader.handle(), h);
    if (e == nullptr) continue;
    MatchedWriter w{h, {}};
    static_assert(sizeof(w.guid) == sizeof(e->key.v));
    std::memcpy(w.guid.data(), e->key.v, w.guid.size());
    dds_builtintopic_free_endpoint(e);
    out.push_back(w);
  }
  return out;
}

template <class Msg>
std::optional<Guid> ReaderOf<Msg>::matched_writer_guid(std::uint64_t publication) const {
  dds_builtintopic_endpoint_t* e =
      dds_get_matched_publication_data(impl_->reader.handle(), publication);
  if (e == nullptr) return std::nullopt;
  Guid g{};
  std::memcpy(g.data(), e->key.v, g.size());
  dds_builtintopic_free_endpoint(e);
  return g;
}

template <class Msg>
bool ReaderOf<Msg>::wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
  return impl_->reader.wait_for_writers(count, timeout);
}

template class WriterOf<PlanRequestMsg>;
template class ReaderOf<PlanRequestMsg>;
template class WriterOf<PlanReplyMsg>;
template class ReaderOf<PlanReplyMsg>;
template class WriterOf<CancelMsg>;
template class ReaderOf<CancelMsg>;
template class WriterOf<MapMsg>;
template class ReaderOf<MapMsg>;
template class WriterOf<ServerStatusMsg>;
template class ReaderOf<ServerStatusMsg>;

}  // namespace rstar::wire
