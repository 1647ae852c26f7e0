// The guard every sample from the wire passes before it enters a reader's history: its bytes are
// deserialized behind a catch of every exception (fastcdr throws BadParamException on a bool
// byte of 2 and NotEnoughMemoryException on a length past the end; the generated type support
// catches only the second), and the deserialized sample is judged by the reader's check (the
// message kind's validation and the own table: foos/service/validate.h). A sample refused is
// dropped there, on the receive thread, and never reaches the reader's history, so it cannot
// evict a good sample of its instance either; it is counted per topic and per reason kind
// (guard_counts(), which the services publish in foos/diagnostics) and logged at most once a
// second per topic and kind, with its values.
//
// The guard is a Fast DDS content filter (a ContentFilteredTopic of the class kGuardFilterClass
// for each reader): Fast DDS evaluates a reader's filter before the sample is added to its
// history (StatefulReader::processDataMsg, 2.9.1). The bus's writers do no writer-side filtering
// (writer_qos), so every reader filters for itself. One gap: a remote writer that says it
// evaluated this reader's filter already (the RTPS content-filter info of the sample) skips it;
// such a sample still cannot crash the reader (the guarded type support, GuardedType, catches
// every exception on take too) but its values are not checked: with DDS Security only permitted
// writers are matched at all (docs/threat-model.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace foos::bus {

namespace dds = eprosima::fastdds::dds;

inline constexpr const char* kGuardFilterClass = "FOOS_GUARD";

// What a reader's check says of a sample.
struct Verdict {
  enum class Fate { Accept, Foreign, Drop };
  Fate fate = Fate::Accept;
  // Drop: the reason's kind, a string literal (the counters' key, so they stay bounded), and
  // the values for the log line.
  const char* kind = "";
  std::string detail;

  static Verdict accept() { return {}; }
  // Another table's sample on a shared domain: not for this reader, not a fault (counted apart,
  // not logged).
  static Verdict foreign() { return {Fate::Foreign, "", {}}; }
  static Verdict drop(const char* kind, std::string detail = {}) {
    return {Fate::Drop, kind, std::move(detail)};
  }
  bool accepted() const { return fate == Fate::Accept; }
};

// A reader's check: the table it reads (announced with the reader in discovery, so that a
// writer can count its own table's readers: Participant::readers_of; empty: any table), the
// validation of a sample (none: every well-formed sample), and who a sample says it comes from
// (an agent's id, a process's name, and the role it acts in; none: it says nothing). Under DDS
// Security a sample whose writer did not authenticate as the identity and role it claims is
// refused (kImpostor: bus.h, Reader).
struct Claim {
  const std::string* name = nullptr;  // the agent id or process name (never null in a claim)
  const char* role = nullptr;         // the role it acts in, if the message says
};
template <class T>
struct Check {
  std::string table_id;
  std::function<Verdict(const T&)> validate;
  std::function<Claim(const T&)> claimed;
};

// The reason kind of a sample whose bytes do not deserialize as the topic's type.
inline constexpr const char* kMalformed = "malformed";
// ... of a sample, under DDS Security, whose writer authenticated as another identity than the
// agent or process it names, or in another role (or as none the bus could check: identity.h).
inline constexpr const char* kImpostor = "impostor";

// What the guards of this process's readers did, per topic (the readers of one topic summed).
struct GuardCounts {
  std::string topic;
  uint64_t accepted = 0, foreign = 0;
  std::map<std::string, uint64_t> dropped;  // by reason kind
  uint64_t deadlines_missed = 0;            // real time only (qos.h)
  uint64_t dropped_total() const;
};
std::vector<GuardCounts> guard_counts();
// Every drop of every guard in this process, and the last one's "topic: kind: detail".
uint64_t guard_dropped_total();
std::string guard_last_drop();

// One reader's filter: deserializes, checks, counts, logs. `judge` is the typed part.
class GuardFilter : public dds::IContentFilter {
 public:
  explicit GuardFilter(std::string topic);
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& info,
                const GUID_t& reader_guid) const override;
  const std::string& topic() const { return topic_; }
  // A sample this filter accepted, refused after all by what only the reader knows (its
  // writer): counted and logged as the filter's own drops are.
  void refuse(const char* kind, const std::string& detail) const;
  // The reader's DEADLINE passed `n` more times without a sample (qos.h); a writer's QoS did
  // not fit the reader's (logged once per topic and policy: with FOOS_CLOCK differing between
  // processes, a deadline the writer does not offer).
  void deadline_missed(uint64_t n) const;
  void incompatible(uint32_t policy_id) const;

 protected:
  virtual Verdict judge(const SerializedPayload& payload) const = 0;

 private:
  void count_drop(const char* kind, const std::string& detail) const;
  std::string topic_;
  void* entry_ = nullptr;  // the topic's counts in the process's ledger (guard.cpp)
};

template <class T, class PubSubType>
class TypedGuard : public GuardFilter {
 public:
  TypedGuard(std::string topic, Check<T> check)
      : GuardFilter(std::move(topic)), check_(std::move(check)) {}

 protected:
  Verdict judge(const SerializedPayload& payload) const override {
    thread_local T sample;  // reused: a camera frame's buffer is not reallocated per sample
    try {
      thread_local PubSubType type;
      if (!type.deserialize(const_cast<SerializedPayload*>(&payload), &sample))
        return Verdict::drop(kMalformed,
                             "does not deserialize (" + std::to_string(payload.length) + " bytes)");
    } catch (const std::exception& e) {
      return Verdict::drop(
          kMalformed, std::string(e.what()) + " (" + std::to_string(payload.length) + " bytes)");
    } catch (...) {
      return Verdict::drop(kMalformed, std::to_string(payload.length) + " bytes");
    }
    return check_.validate ? check_.validate(sample) : Verdict::accept();
  }

 private:
  Check<T> check_;
};

// The generated type support with every exception of deserialize and getKey caught: the second
// wall behind the guard (a sample that skipped the filter, see above).
template <class PubSubType>
class GuardedType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSubType::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5 = false) override {
    try {
      return PubSubType::getKey(data, handle, force_md5);
    } catch (...) {
      return false;
    }
  }
};

// The participant's factory of guard filters: a reader's filter is registered under an id, its
// ContentFilteredTopic's expression.
class GuardFactory : public dds::IContentFilterFactory {
 public:
  std::string add(GuardFilter* filter);
  void remove(const std::string& id);
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const dds::TopicDataType* data_type,
                                     const char* filter_expression,
                                     const ParameterSeq& filter_parameters,
                                     dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     dds::IContentFilter* filter_instance) override;

 private:
  std::mutex mutex_;
  uint64_t next_ = 0;
  std::map<std::string, GuardFilter*> filters_;
};

}  // namespace foos::bus
