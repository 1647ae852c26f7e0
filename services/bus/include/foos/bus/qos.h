// The QoS of every topic, in one place with the reason for each choice (qos.cpp).
#pragma once

#include <cstdint>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <optional>
#include <string>

namespace foos::bus {

// The topics whose instance only one writer may drive at a time (OWNERSHIP EXCLUSIVE): a side's
// motor commands. The strongest live writer owns it; the others' samples reach no reader.
bool exclusive_topic(const std::string& topic);
// A writer's ownership strength unless given: this process's start in seconds since
// 2026-01-01, so that a restarted control outranks the one it replaces at once (the dead one
// stays alive to DDS until its lease runs out, 3-7 s).
int32_t process_ownership_strength();

// DEADLINE, in real time only: a table's state (table_state, rod_feedback) and its commands
// (rod_command, motor_command) come at 50-100 Hz, so a reader that gets none of its table for
// kDeadlinePeriodS counts a missed deadline (Diagnostics.deadlines_missed). Lockstep has no
// rate (a table waits for its slowest agent, or is paused), so there it is off. Real time is
// FOOS_CLOCK=realtime in the process's environment (the cluster files set it from ${CLOCK}),
// which every process of a table must share: a reader asking a deadline does not match a
// writer offering none (the reader logs the mismatch).
inline constexpr double kDeadlinePeriodS = 0.1;
bool deadline_topic(const std::string& topic);
bool realtime_deadlines();  // FOOS_CLOCK=realtime now (read as each writer or reader is made)

// `ownership_strength`: for an exclusive topic; none = process_ownership_strength().
eprosima::fastdds::dds::DataWriterQos writer_qos(const std::string& topic,
                                                 std::optional<int32_t> ownership_strength = {});
// keep_all: an observer that must not lose a sample (the recorder) keeps every one it receives,
// whatever the topic's own history depth (which serves the latest-value readers).
eprosima::fastdds::dds::DataReaderQos reader_qos(const std::string& topic, bool keep_all = false);

}  // namespace foos::bus
