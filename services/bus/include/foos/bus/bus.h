// The bus: one Fast DDS participant per process, typed writers and readers with the QoS of their
// topic (qos.h), and a clean shutdown on SIGINT/SIGTERM. Services wire topics to the libraries
// with it; no library outside services/ sees DDS.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/bus/guard.h"
#include "foos/bus/identity.h"
#include "foos/bus/qos.h"

namespace foos::bus {

namespace dds = eprosima::fastdds::dds;

// Topic names (docs/spec.md).
inline constexpr const char* kTableStateTopic = "foos/table_state";
inline constexpr const char* kRodFeedbackTopic = "foos/rod_feedback";
inline constexpr const char* kBallTopic = "foos/ball";
inline constexpr const char* kMatchTopic = "foos/match";
inline constexpr const char* kSimControlTopic = "foos/sim_control";
// Lockstep acks (SimControl of kind 2), apart from the registrations on sim_control: only
// foos-sim (and the recorder) reads them, so a referee's ack of each decision tick does not wake
// the controls, which read sim_control for their players' registrations. A topic per role that
// acks, so that DDS Security's permissions let each role write only its own and foos-sim takes
// from each topic only its role's actions (docs/spec.md 5): the referee's (serve, remove the
// ball), a sensor's (none), a player's (reset the table).
inline constexpr const char* kRefereeAckTopic = "foos/lockstep_ack/referee";
inline constexpr const char* kSensorAckTopic = "foos/lockstep_ack/sensor";
inline constexpr const char* kPlayerAckTopic = "foos/lockstep_ack/player";
inline constexpr const char* kDiagnosticsTopic = "foos/diagnostics";
inline constexpr const char* kCameraFrameTopic = "foos/camera_frame";

// UDP socket buffers asked for (deploy/dds/*.xml ask the same): with the OS default (208 kB)
// the two 640x480 camera frames of a tick (300 kB each) overflowed the receiver, and lockstep
// waited for the resend: 20 decision ticks/s with vision in the loop, 257 with these. The
// kernel caps them at net.core.rmem_max and wmem_max (socket_buffer_warning()).
inline constexpr int kSocketBufferBytes = 4 * 1024 * 1024;
// A warning to log when the kernel's limits cap the socket buffers below kSocketBufferBytes
// (naming the sysctl that raises them), else empty.
std::string socket_buffer_warning();

// How long a participant that stopped announcing itself (killed, unplugged) stays matched, in
// seconds, unless a profile file sets another lease (see Participant).
inline constexpr int kLeaseS = 3;
// foos/home/rod_command, foos/away/rod_command
std::string rod_command_topic(int side);
// foos/home/motor_command, foos/away/motor_command: one topic a side, so that permissions let
// only that side's control write it (docs/threat-model.md).
std::string motor_command_topic(int side);

// SIGINT and SIGTERM end the process's loops: install once at the start of main (before any
// thread is created, so every thread inherits the blocked signals), then poll requested() or
// sleep with wait_for(), which returns early on a signal.
class Shutdown {
 public:
  static void install();
  static bool requested();
  static void request();  // as if a signal came: for tests and for a service ending itself
  // Sleeps up to `timeout`; true when shutdown was requested.
  static bool wait_for(std::chrono::nanoseconds timeout);
};

// Samples from a reader's listener thread to the service's own loop.
template <class T>
class Mailbox {
 public:
  void push(T sample) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(sample));
    }
    cv_.notify_all();
  }
  // Waits up to `timeout` for a sample; false on timeout or shutdown.
  bool pop(T& out, std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (queue_.empty()) {
      if (Shutdown::requested()) return false;
      const auto slice = std::min<std::chrono::nanoseconds>(
          deadline - std::chrono::steady_clock::now(), std::chrono::milliseconds(20));
      if (slice <= std::chrono::nanoseconds(0)) return false;
      cv_.wait_for(lock, slice);
    }
    out = std::move(queue_.front());
    queue_.pop_front();
    return true;
  }
  bool try_pop(T& out) { return pop(out, std::chrono::nanoseconds(0)); }
  // Moves every queued sample to the end of `out` under one lock, without waiting; how many.
  size_t drain(std::vector<T>& out) {
    std::lock_guard lock(mutex_);
    const size_t n = queue_.size();
    for (T& s : queue_) out.push_back(std::move(s));
    queue_.clear();
    return n;
  }
  size_t size() const {
    std::lock_guard lock(mutex_);
    return queue_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> queue_;
};

class Participant;

template <class T, class PubSubType>
class Writer {
 public:
  // `ownership_strength`: on an exclusive topic (qos.h), this writer's; none: the process's.
  Writer(Participant& p, const std::string& topic,
         std::optional<int32_t> ownership_strength = std::nullopt);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  bool write(const T& sample) { return writer_->write(const_cast<T*>(&sample)); }
  int matched() const { return matched_.load(); }
  // Waits until at least n readers matched; false on timeout or shutdown.
  bool wait_for_readers(int n, std::chrono::milliseconds timeout) const;

 private:
  struct Listener : dds::DataWriterListener {
    std::atomic<int>* matched;
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      matched->store(s.current_count);
    }
  };
  Participant& participant_;
  dds::Topic* topic_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
  Listener listener_;
};

template <class T, class PubSubType>
class Reader {
 public:
  // `on_sample` runs on the participant's listener thread, once per sample that passed the
  // guard (guard.h): well-formed bytes, and accepted by `check` (none: every well-formed
  // sample). keep_all: see reader_qos.
  Reader(Participant& p, const std::string& topic, std::function<void(T&&)> on_sample,
         bool keep_all = false, Check<T> check = {});
  // The same, `on_sample` also given the identity the sample's writer authenticated as
  // (unknown when unsecured: Participant::identity_of), for a recorder.
  Reader(Participant& p, const std::string& topic,
         std::function<void(T&&, const Identity& writer)> on_sample, bool keep_all, Check<T> check);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  int matched() const { return matched_.load(); }
  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const;

 private:
  // Both callbacks are set before the DDS reader exists: a sample may arrive at once.
  Reader(Participant& p, const std::string& topic, std::function<void(T&&)> on_sample,
         std::function<void(T&&, const Identity&)> on_sample_from, bool keep_all, Check<T> check);
  struct Listener : dds::DataReaderListener {
    std::function<void(T&&)> on_sample;
    std::function<void(T&&, const Identity&)> on_sample_from;  // or this one
    std::function<Claim(const T&)> claimed;                    // Check::claimed
    const Participant* participant = nullptr;
    const GuardFilter* guard = nullptr;
    std::atomic<int>* matched;
    void on_data_available(dds::DataReader* reader) override;  // after Participant, below
    // Under DDS Security, a sample that names its agent or process is taken only from a writer
    // that authenticated as it (the writer's GUID is not in the content filter's sample info
    // in Fast DDS 2.9, so this check is here, after the guard).
    bool authentic(const T& sample, const dds::SampleInfo& info) const;
    void on_subscription_matched(dds::DataReader*,
                                 const dds::SubscriptionMatchedStatus& s) override {
      matched->store(s.current_count);
    }
    // Real time only (qos.h): counted per topic, published in foos/diagnostics.
    void on_requested_deadline_missed(dds::DataReader*,
                                      const dds::RequestedDeadlineMissedStatus& s) override {
      guard->deadline_missed(s.total_count_change);
    }
    void on_requested_incompatible_qos(dds::DataReader*,
                                       const dds::RequestedIncompatibleQosStatus& s) override {
      guard->incompatible(s.last_policy_id);
    }
  };
  Participant& participant_;
  dds::Topic* topic_ = nullptr;
  TypedGuard<T, PubSubType> guard_;
  dds::ContentFilteredTopic* guarded_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
  Listener listener_;
};

// One DDS participant: created from the default profile of `profile_file`, or of the file
// named by FASTDDS_DEFAULT_PROFILES_FILE or FASTRTPS_DEFAULT_PROFILES_FILE (Fast DDS 2's name;
// see deploy/dds/), or without any with UDP only, on domain FOOS_DOMAIN (default 0). A file that
// is missing or not valid XML is refused (std::runtime_error naming it).
class Participant {
 public:
  explicit Participant(const std::string& name, const std::string& profile_file = "");
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DomainParticipant* get() { return participant_; }
  dds::Publisher* publisher() { return publisher_; }
  dds::Subscriber* subscriber() { return subscriber_; }
  // Registers the type on first use and returns the (shared) topic.
  template <class PubSubType>
  dds::Topic* topic(const std::string& name) {
    std::lock_guard lock(mutex_);
    PubSubType probe;
    const std::string type_name = probe.getName();
    if (!participant_->find_type(type_name))
      dds::TypeSupport(new GuardedType<PubSubType>()).register_type(participant_);
    if (auto* d = participant_->lookup_topicdescription(name)) return static_cast<dds::Topic*>(d);
    dds::Topic* t = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("cannot create topic " + name);
    return t;
  }
  // A reader's view of `topic` through `guard` (guard.h), announcing the table it reads (its
  // filter's parameter), and its removal.
  dds::ContentFilteredTopic* guarded_topic(dds::Topic* topic, GuardFilter* guard,
                                           const std::string& table_id);
  // Readers of `topic` in the domain (this participant's too) that read table `table_id`: a
  // guarded reader of that table, or a reader of every table (no guard's table). Another
  // table's readers are not counted.
  int readers_of(const std::string& topic, const std::string& table_id) const;
  void remove_guarded_topic(dds::ContentFilteredTopic* guarded);
  // Whether this participant runs with DDS Security (FOOS_SECURITY_DIR).
  bool secured() const { return secured_; }
  // The identity (identity.h) the participant of `writer` authenticated as, this
  // participant's own included; unknown when unsecured, not discovered, or announced with a
  // subject its GUID does not carry.
  Identity identity_of(const eprosima::fastrtps::rtps::GUID_t& writer) const;

 private:
  GuardFactory guards_;  // before participant_: it outlives the filtered topics
  std::map<dds::ContentFilteredTopic*, std::string> guard_ids_;
  std::mutex mutex_;
  // Discovered readers: topic and the table they read ("" any), by GUID.
  struct Discovery;
  std::unique_ptr<Discovery> discovery_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  bool secured_ = false;
};

template <class T, class P>
Writer<T, P>::Writer(Participant& p, const std::string& topic,
                     std::optional<int32_t> ownership_strength)
    : participant_(p) {
  topic_ = p.topic<P>(topic);
  listener_.matched = &matched_;
  writer_ =
      p.publisher()->create_datawriter(topic_, writer_qos(topic, ownership_strength), &listener_);
  if (!writer_) throw std::runtime_error("cannot create a writer on " + topic);
}

template <class T, class P>
Writer<T, P>::~Writer() {
  // Give the matched readers a moment to acknowledge what was written last (the recorder must
  // get a service's final samples), then leave.
  writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 500000000));
  participant_.publisher()->delete_datawriter(writer_);
}

template <class T, class P>
bool Writer<T, P>::wait_for_readers(int n, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (matched_.load() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    if (Shutdown::wait_for(std::chrono::milliseconds(5))) return false;
  }
  return true;
}

template <class T, class P>
Reader<T, P>::Reader(Participant& p, const std::string& topic, std::function<void(T&&)> on_sample,
                     std::function<void(T&&, const Identity&)> on_sample_from, bool keep_all,
                     Check<T> check)
    : participant_(p), guard_(topic, check) {
  const std::string table_id = check.table_id;
  topic_ = p.topic<P>(topic);
  guarded_ = p.guarded_topic(topic_, &guard_, table_id);
  listener_.on_sample = std::move(on_sample);
  listener_.on_sample_from = std::move(on_sample_from);
  listener_.claimed = check.claimed;
  listener_.participant = &p;
  listener_.guard = &guard_;
  listener_.matched = &matched_;
  reader_ = p.subscriber()->create_datareader(guarded_, reader_qos(topic, keep_all), &listener_);
  if (!reader_) throw std::runtime_error("cannot create a reader on " + topic);
}

template <class T, class P>
Reader<T, P>::Reader(Participant& p, const std::string& topic,
                     std::function<void(T&&, const Identity& writer)> on_sample, bool keep_all,
                     Check<T> check)
    : Reader(p, topic, {}, std::move(on_sample), keep_all, std::move(check)) {}

template <class T, class P>
Reader<T, P>::Reader(Participant& p, const std::string& topic, std::function<void(T&&)> on_sample,
                     bool keep_all, Check<T> check)
    : Reader(p, topic, std::move(on_sample), {}, keep_all, std::move(check)) {}

template <class T, class P>
void Reader<T, P>::Listener::on_data_available(dds::DataReader* reader) {
  T sample;
  dds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || !authentic(sample, info)) continue;
    if (on_sample_from)
      on_sample_from(std::move(sample),
                     participant->secured()
                         ? participant->identity_of(info.sample_identity.writer_guid())
                         : Identity{});
    else
      on_sample(std::move(sample));
  }
}

template <class T, class P>
bool Reader<T, P>::Listener::authentic(const T& sample, const dds::SampleInfo& info) const {
  if (!claimed || !participant->secured()) return true;
  const Claim claim = claimed(sample);
  const Identity writer = participant->identity_of(info.sample_identity.writer_guid());
  if (writer.known() && writer.name == *claim.name && (!claim.role || writer.role == claim.role))
    return true;
  guard->refuse(kImpostor,
                "'" + claim.name->substr(0, 64) + "'" +
                    (claim.role ? std::string(" as ") + claim.role : std::string()) +
                    " written by " +
                    (writer.known() ? "the identity '" + writer.name + "' (" + writer.role + ")"
                                    : std::string("an unknown identity")));
  return false;
}

template <class T, class P>
Reader<T, P>::~Reader() {
  reader_->set_listener(nullptr);
  participant_.subscriber()->delete_datareader(reader_);
  participant_.remove_guarded_topic(guarded_);
}

template <class T, class P>
bool Reader<T, P>::wait_for_writers(int n, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (matched_.load() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    if (Shutdown::wait_for(std::chrono::milliseconds(5))) return false;
  }
  return true;
}

}  // namespace foos::bus
