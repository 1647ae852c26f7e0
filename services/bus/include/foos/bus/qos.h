// The QoS of every topic, in one place with the reason for each choice (qos.cpp).
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <string>

namespace foos::bus {

eprosima::fastdds::dds::DataWriterQos writer_qos(const std::string& topic);
eprosima::fastdds::dds::DataReaderQos reader_qos(const std::string& topic);

}  // namespace foos::bus
