#include "foos/bus/qos.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <stdexcept>

namespace foos::bus {

namespace dds = eprosima::fastdds::dds;

// Two controls of one side (a second one started by mistake, a stale one) would otherwise both
// drive the same rods, their commands interleaved sample by sample.
bool exclusive_topic(const std::string& topic) {
  return topic == "foos/home/motor_command" || topic == "foos/away/motor_command";
}

int32_t process_ownership_strength() {
  static const int32_t strength = [] {
    constexpr int64_t k2026 = 1767225600;  // 2026-01-01T00:00:00Z
    const int64_t now = std::chrono::duration_cast<std::chrono::seconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    return static_cast<int32_t>(std::clamp<int64_t>(now - k2026, 0, INT32_MAX));
  }();
  return strength;
}

bool deadline_topic(const std::string& topic) {
  return topic == "foos/table_state" || topic == "foos/rod_feedback" ||
         topic == "foos/home/rod_command" || topic == "foos/away/rod_command" ||
         topic == "foos/home/motor_command" || topic == "foos/away/motor_command";
}

bool realtime_deadlines() {
  const char* c = std::getenv("FOOS_CLOCK");
  return c != nullptr && std::string(c) == "realtime";
}

namespace {

struct TopicQos {
  bool reliable;
  bool transient_local;
  int depth;  // 0: keep all
  // A writer's history depth where it differs from the readers' (0: same as depth).
  int writer_depth = 0;
};

// Why each topic has the QoS it has:
// - table_state, rod_feedback: the simulator's clock. Reliable and keep-all, so lockstep agents
//   and the recorder see every tick; a slow reader slows the simulator (lockstep runs "as fast
//   as the slowest participant") instead of losing samples.
// - <side>/rod_command, <side>/motor_command: the latest intent matters, but lockstep waits for
// each
//   tick's answer, so reliable with a short history.
// - match: transient-local, last one: a late joiner (a display, a restarted referee) gets the
//   current score at once. The writer keeps the last 32: with a history of one, a state written
//   just after another (a goal, then the end) replaced the first before a slow reader (the
//   recorder) had acknowledged it, and the recording lost it.
// - sim_control: transient-local, last per agent (keyed by agent id): a simulator that starts
//   after its agents still learns who registered.
// - lockstep_ack/<role>: the same, so that an ack written before the simulator's reader matched
// still
//   arrives; an agent has at most one ack outstanding (the next tick comes only after it), and
//   stale ones carry their tick and are ignored.
// - ball: reliable, short history: agents in lockstep read each estimate.
// - diagnostics: transient-local, last per process: a monitor joining late sees every counter.
// - camera_frame: reliable, last few: in lockstep the simulator waits for the vision's ack of
//   each tick, so no frame may be lost on the way; in real time a slow reader only loses old
//   frames (keep-last replaces them, the writer never blocks), and a late frame is worth nothing.
TopicQos topic_qos(const std::string& topic) {
  if (topic == "foos/table_state" || topic == "foos/rod_feedback") return {true, false, 0};
  if (topic == "foos/home/rod_command" || topic == "foos/away/rod_command" ||
      topic == "foos/home/motor_command" || topic == "foos/away/motor_command")
    return {true, false, 16};
  if (topic == "foos/match") return {true, true, 1, 32};
  if (topic == "foos/sim_control" || topic.rfind("foos/lockstep_ack/", 0) == 0)
    return {true, true, 1};
  if (topic == "foos/ball") return {true, false, 16};
  if (topic == "foos/diagnostics") return {true, true, 1};
  if (topic == "foos/camera_frame") return {true, false, 4};
  // The transport benchmark's ping-pong: like a command, reliable with a short history.
  if (topic == "foos/bench/ping" || topic == "foos/bench/pong") return {true, false, 16};
  throw std::invalid_argument("no QoS is defined for topic " + topic);
}

// Keep-all samples per instance (table). A writer keeps each until every reliable reader has
// acknowledged it, a killed reader's until Fast DDS finds it dead (3-7 s with kLeaseS = 3):
// 20,000 last 8 s at 2,500 writes/s (a lockstep table runs 1,000-2,100 ticks/s), so the writer
// never blocks on a dead reader
// (Services.KilledReaderIsUnmatchedWithinTheLeaseAndNeverBlocksTheTableState; with 5,000 it
// blocked after 2.5 s at 2,000/s). The writer allocates each sample at its size (a table state
// is at most 11 kB, typically well under 1 kB), not 20,000 of the largest. Readers take each
// sample at once and keep 5,000.
constexpr int kKeepAllWriterSamples = 20000;
constexpr int kKeepAllReaderSamples = 5000;
constexpr int kMaxInstances = 256;  // per keep-last reader or writer

template <class Q>
void apply(const std::string& topic, const TopicQos& t, Q& q, int keep_all_samples) {
  // Readers and writers of a topic must agree on the kind, or they never match.
  if (exclusive_topic(topic)) q.ownership().kind = dds::EXCLUSIVE_OWNERSHIP_QOS;
  // Both offer and ask the same period (a writer must offer at most what a reader asks).
  if (deadline_topic(topic) && realtime_deadlines())
    q.deadline().period = eprosima::fastrtps::Duration_t(kDeadlinePeriodS);
  q.reliability().kind =
      t.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      t.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  if (t.depth == 0) {
    q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 8 * keep_all_samples;
    q.resource_limits().max_instances = 8;  // tables sharing the domain
    q.resource_limits().max_samples_per_instance = keep_all_samples;
  } else {
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = t.depth;
    // Instances (a table's agents on sim_control and lockstep_ack, its processes on
    // diagnostics, its sides on motor_command) chosen, not Fast DDS's default of 10: 12 agent
    // ids written once on sim_control left a simulator deaf to its own agents. Another table's
    // samples never take an instance here (the guard refuses them before the history), so
    // these are one table's: kMaxInstances is far above the 5-9 agents of a match. A
    // participant writing more ids of the own table still squats them (threat-model.md).
    q.resource_limits().max_instances = kMaxInstances;
    q.resource_limits().max_samples_per_instance = t.depth;
    q.resource_limits().max_samples = kMaxInstances * t.depth;
  }
}

}  // namespace

dds::DataWriterQos writer_qos(const std::string& topic, std::optional<int32_t> ownership_strength) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  TopicQos t = topic_qos(topic);
  if (t.writer_depth > 0) t.depth = t.writer_depth;
  apply(topic, t, q, kKeepAllWriterSamples);
  if (exclusive_topic(topic))
    q.ownership_strength().value =
        static_cast<uint32_t>(ownership_strength.value_or(process_ownership_strength()));
  if (t.depth == 0)
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
  // A full keep-all reader blocks the writer this long before the write fails.
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
  // Heartbeats every 100 ms instead of 3 s: readers acknowledge (and recover losses) promptly,
  // so a writer closing at the end of a run knows its last samples arrived.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
  q.reliable_writer_qos().times.nackSupressionDuration =
      eprosima::fastrtps::Duration_t(0, 10000000);
  // No writer-side content filtering: each reader's guard filters for itself (guard.h).
  q.writer_resource_limits().reader_filters_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig::fixed_size_configuration(0);
  return q;
}

dds::DataReaderQos reader_qos(const std::string& topic, bool keep_all) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  TopicQos t = topic_qos(topic);
  if (keep_all) t.depth = 0;
  apply(topic, t, q, kKeepAllReaderSamples);
  return q;
}

}  // namespace foos::bus
