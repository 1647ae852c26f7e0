#include "foos/bus/guard.h"

#include <chrono>
#include <iostream>

namespace foos::bus {

namespace {

// One topic's counts in the process: the accepted and foreign counts are atomics (the path of
// every good sample takes no lock), the drops under the ledger's mutex.
struct Entry {
  std::atomic<uint64_t> accepted{0}, foreign{0}, deadlines_missed{0};
  std::map<std::string, uint64_t> dropped;
};

// The process's counts, by topic, and the rate limit of the log lines, by topic and kind.
struct Ledger {
  std::mutex mutex;
  std::map<std::string, Entry> topics;  // nodes stay put: filters keep pointers to them
  std::map<std::pair<std::string, std::string>, std::chrono::steady_clock::time_point> logged;
  uint64_t dropped = 0;
  std::string last;
};

Ledger& ledger() {
  static Ledger* l = new Ledger;  // never destroyed: receive threads may outlive static exit
  return *l;
}

}  // namespace

uint64_t GuardCounts::dropped_total() const {
  uint64_t n = 0;
  for (const auto& [kind, count] : dropped) n += count;
  return n;
}

std::vector<GuardCounts> guard_counts() {
  Ledger& l = ledger();
  std::lock_guard lock(l.mutex);
  std::vector<GuardCounts> out;
  for (const auto& [topic, e] : l.topics) {
    GuardCounts c;
    c.topic = topic;
    c.accepted = e.accepted.load(std::memory_order_relaxed);
    c.foreign = e.foreign.load(std::memory_order_relaxed);
    c.deadlines_missed = e.deadlines_missed.load(std::memory_order_relaxed);
    c.dropped = e.dropped;
    out.push_back(std::move(c));
  }
  return out;
}

uint64_t guard_dropped_total() {
  Ledger& l = ledger();
  std::lock_guard lock(l.mutex);
  return l.dropped;
}

std::string guard_last_drop() {
  Ledger& l = ledger();
  std::lock_guard lock(l.mutex);
  return l.last;
}

GuardFilter::GuardFilter(std::string topic) : topic_(std::move(topic)) {
  Ledger& l = ledger();
  std::lock_guard lock(l.mutex);
  entry_ = &l.topics[topic_];
}

bool GuardFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                           const GUID_t&) const {
  const Verdict v = judge(payload);
  Entry& e = *static_cast<Entry*>(entry_);
  switch (v.fate) {
    case Verdict::Fate::Accept:
      e.accepted.fetch_add(1, std::memory_order_relaxed);
      return true;
    case Verdict::Fate::Foreign:
      e.foreign.fetch_add(1, std::memory_order_relaxed);
      return false;
    case Verdict::Fate::Drop:
      break;
  }
  count_drop(v.kind, v.detail);
  return false;
}

void GuardFilter::refuse(const char* kind, const std::string& detail) const {
  static_cast<Entry*>(entry_)->accepted.fetch_sub(1, std::memory_order_relaxed);
  count_drop(kind, detail);
}

void GuardFilter::deadline_missed(uint64_t n) const {
  static_cast<Entry*>(entry_)->deadlines_missed.fetch_add(n, std::memory_order_relaxed);
}

void GuardFilter::incompatible(uint32_t policy_id) const {
  Ledger& l = ledger();
  std::lock_guard lock(l.mutex);
  const std::string kind = "incompatible QoS " + std::to_string(policy_id);
  if (l.logged.count({topic_, kind})) return;
  l.logged[{topic_, kind}] = std::chrono::steady_clock::now();
  std::cerr << program_invocation_short_name << ": a writer of " << topic_
            << " does not match a reader here: its QoS (policy id " << policy_id
            << (policy_id == 4 ? ", DEADLINE" : "")
            << ") does not fit; with DEADLINE, every process of a table must have the same "
               "FOOS_CLOCK (docs/spec.md 4)"
            << std::endl;
}

void GuardFilter::count_drop(const char* kind, const std::string& detail) const {
  Entry& e = *static_cast<Entry*>(entry_);
  Ledger& l = ledger();
  std::lock_guard lock(l.mutex);
  const uint64_t n = ++e.dropped[kind];
  ++l.dropped;
  l.last = topic_ + ": " + kind + (detail.empty() ? "" : ": " + detail);
  const auto now = std::chrono::steady_clock::now();
  auto& last = l.logged[{topic_, kind}];
  if (n == 1 || now - last >= std::chrono::seconds(1)) {
    last = now;
    std::cerr << program_invocation_short_name << ": dropped a sample on " << l.last << " (" << n
              << " of this kind so far)" << std::endl;
  }
}

std::string GuardFactory::add(GuardFilter* filter) {
  std::lock_guard lock(mutex_);
  const std::string id = "foos_guard_" + std::to_string(next_++);
  filters_[id] = filter;
  return id;
}

void GuardFactory::remove(const std::string& id) {
  std::lock_guard lock(mutex_);
  filters_.erase(id);
}

eprosima::fastrtps::types::ReturnCode_t GuardFactory::create_content_filter(
    const char*, const char*, const dds::TopicDataType*, const char* filter_expression,
    const ParameterSeq&, dds::IContentFilter*& filter_instance) {
  // nullptr: only the parameters change (ours have none); the filter stays.
  if (filter_expression == nullptr)
    return filter_instance ? eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK
                           : eprosima::fastrtps::types::ReturnCode_t::RETCODE_BAD_PARAMETER;
  std::lock_guard lock(mutex_);
  const auto it = filters_.find(filter_expression);
  // Another process's reader's guard (writer-side filtering, which the bus's writers do not
  // do): not ours to evaluate.
  if (it == filters_.end()) return eprosima::fastrtps::types::ReturnCode_t::RETCODE_BAD_PARAMETER;
  filter_instance = it->second;
  return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

eprosima::fastrtps::types::ReturnCode_t GuardFactory::delete_content_filter(const char*,
                                                                            dds::IContentFilter*) {
  return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;  // the reader owns its filter
}

}  // namespace foos::bus
