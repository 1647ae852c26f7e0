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

// `ownership_strength`: for an exclusive topic; none = process_ownership_strength().
eprosima::fastdds::dds::DataWriterQos writer_qos(const std::string& topic,
                                                 std::optional<int32_t> ownership_strength = {});
// keep_all: an observer that must not lose a sample (the recorder) keeps every one it receives,
// whatever the topic's own history depth (which serves the latest-value readers).
eprosima::fastdds::dds::DataReaderQos reader_qos(const std::string& topic, bool keep_all = false);

}  // namespace foos::bus
