// The recorded topic types to and from their wire bytes, through the PubSubType fastddsgen
// generated for each (the same code a DataWriter serializes with), so a recording holds what
// the bus carried.
#include <fastcdr/exceptions/Exception.h>
#include <foosPubSubTypes.h>

#include <cstring>
#include <stdexcept>

#include "foos/recording/recording.h"

namespace foos::recording {

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class T>
struct Support;
#define FOOS_RECORDING_SUPPORT(T)    \
  template <>                        \
  struct Support<msg::T> {           \
    using type = msg::T##PubSubType; \
  };
FOOS_RECORDING_SUPPORT(TableState)
FOOS_RECORDING_SUPPORT(RodFeedback)
FOOS_RECORDING_SUPPORT(BallEstimate)
FOOS_RECORDING_SUPPORT(RodCommands)
FOOS_RECORDING_SUPPORT(MotorCommand)
FOOS_RECORDING_SUPPORT(MatchState)
FOOS_RECORDING_SUPPORT(SimControl)
FOOS_RECORDING_SUPPORT(Diagnostics)
#undef FOOS_RECORDING_SUPPORT

// One type support and one payload buffer per type and thread, kept: a PubSubType allocates
// its key buffer when made, and the payload grows to the largest sample once.
template <class T>
typename Support<T>::type& support() {
  thread_local typename Support<T>::type s;
  return s;
}

SerializedPayload_t& scratch() {
  thread_local SerializedPayload_t p;
  return p;
}

}  // namespace

template <class T>
const std::string& type_name() {
  static const std::string name = typename Support<T>::type().getName();
  return name;
}

template <class T>
void encode(const T& m, std::string& cdr) {
  auto& s = support<T>();
  void* data = const_cast<T*>(&m);  // the type support's interface; serialize() only reads
  const uint32_t size = s.getSerializedSizeProvider(data)();
  SerializedPayload_t& p = scratch();
  if (p.max_size < size) p.reserve(size);
  // CDR's alignment padding is skipped, not written: zeroed, it does not carry the previous
  // sample's bytes, and the same sample always gives the same bytes.
  std::memset(p.data, 0, size);
  if (!s.serialize(data, &p))
    throw std::runtime_error("cannot serialize a " + type_name<T>() + " sample");
  cdr.assign(reinterpret_cast<const char*>(p.data), p.length);
}

template <class T>
bool decode(std::string_view cdr, T& m) {
  if (cdr.size() < 4) return false;  // not even the encapsulation
  SerializedPayload_t& p = scratch();
  if (p.max_size < cdr.size()) p.reserve(static_cast<uint32_t>(cdr.size()));
  std::memcpy(p.data, cdr.data(), cdr.size());
  p.length = static_cast<uint32_t>(cdr.size());
  try {
    // Only a short buffer is caught inside; a sequence longer than its bound, or a bad
    // encapsulation, throws another of fastcdr's exceptions.
    return support<T>().deserialize(&p, &m);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
}

#define FOOS_RECORDING_INSTANTIATE(T)                        \
  template const std::string& type_name<msg::T>();           \
  template void encode<msg::T>(const msg::T&, std::string&); \
  template bool decode<msg::T>(std::string_view, msg::T&);
FOOS_RECORDING_INSTANTIATE(TableState)
FOOS_RECORDING_INSTANTIATE(RodFeedback)
FOOS_RECORDING_INSTANTIATE(BallEstimate)
FOOS_RECORDING_INSTANTIATE(RodCommands)
FOOS_RECORDING_INSTANTIATE(MotorCommand)
FOOS_RECORDING_INSTANTIATE(MatchState)
FOOS_RECORDING_INSTANTIATE(SimControl)
FOOS_RECORDING_INSTANTIATE(Diagnostics)
#undef FOOS_RECORDING_INSTANTIATE

const std::string& type_name_of(const Payload& payload) {
  return std::visit(
      [](const auto& m) -> const std::string& { return type_name<std::decay_t<decltype(m)>>(); },
      payload);
}

void encode(const Payload& payload, std::string& cdr) {
  std::visit([&](const auto& m) { encode(m, cdr); }, payload);
}

namespace {

template <class T>
std::optional<Payload> decode_as(const Sample& s) {
  T m;
  if (!decode(s.cdr, m))
    throw std::runtime_error(s.topic + ": a sample of " + s.type + " (" +
                             std::to_string(s.cdr.size()) + " bytes) does not deserialize");
  return Payload(std::move(m));
}

}  // namespace

std::optional<Payload> decode(const Sample& s) {
  if (s.type == type_name<msg::TableState>()) return decode_as<msg::TableState>(s);
  if (s.type == type_name<msg::RodFeedback>()) return decode_as<msg::RodFeedback>(s);
  if (s.type == type_name<msg::BallEstimate>()) return decode_as<msg::BallEstimate>(s);
  if (s.type == type_name<msg::RodCommands>()) return decode_as<msg::RodCommands>(s);
  if (s.type == type_name<msg::MotorCommand>()) return decode_as<msg::MotorCommand>(s);
  if (s.type == type_name<msg::MatchState>()) return decode_as<msg::MatchState>(s);
  if (s.type == type_name<msg::SimControl>()) return decode_as<msg::SimControl>(s);
  if (s.type == type_name<msg::Diagnostics>()) return decode_as<msg::Diagnostics>(s);
  return std::nullopt;
}

std::string& table_id_of(Payload& payload) {
  return std::visit([](auto& m) -> std::string& { return m.table_id(); }, payload);
}

const std::string& table_id_of(const Payload& payload) {
  return std::visit([](const auto& m) -> const std::string& { return m.table_id(); }, payload);
}

}  // namespace foos::recording
