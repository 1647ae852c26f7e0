// The QoS of every topic, in one place with the reason for each choice (qos.cpp).
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

namespace foos::bus {

eprosima::fastdds::dds::DataWriterQos writer_qos(const std::string& topic);
// keep_all: an observer that must not lose a sample (the recorder) keeps every one it receives,
// whatever the topic's own history depth (which serves the latest-value readers).
eprosima::fastdds::dds::DataReaderQos reader_qos(const std::string& topic, bool keep_all = false);

}  // namespace foos::bus
