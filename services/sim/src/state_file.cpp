#include "foos/sim/state_file.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "foos/config/files.h"

namespace foos::sim {

namespace {

template <class T>
std::string number(T v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// "key value" -> value, or throws naming `key`.
template <class T>
T field(std::string_view& text, const char* key, const std::string& where) {
  const size_t end = std::min(text.find('\n'), text.size());
  const std::string_view line = text.substr(0, end);
  text.remove_prefix(std::min(text.size(), end + 1));
  const std::string prefix = std::string(key) + " ";
  if (line.substr(0, prefix.size()) != prefix)
    throw std::invalid_argument(where + ": expected '" + key + " ...', got '" +
                                std::string(line.substr(0, 40)) + "'");
  const std::string_view value = line.substr(prefix.size());
  T v{};
  const auto res = std::from_chars(value.data(), value.data() + value.size(), v);
  if (res.ec != std::errc() || res.ptr != value.data() + value.size())
    throw std::invalid_argument(where + ": " + key + ": cannot read '" +
                                std::string(value.substr(0, 40)) + "'");
  return v;
}

}  // namespace

std::string encode(const SimTable::Saved& s) {
  std::string body = std::string(kStateFormat) + "\n";
  body += "epoch " + number(s.epoch) + "\n";
  body += "tick " + number(s.tick) + "\n";
  body += "model_seed " + number(s.model_seed) + "\n";
  body += "paused " + number(s.paused ? 1 : 0) + "\n";
  body += "frame_index " + number(s.frame_index) + "\n";
  body += "next_frame_s " + number(s.next_frame_s) + "\n";
  const std::string state = sim2d::encode(s.state);
  body += "state_bytes " + number(state.size()) + "\n";
  body += state;
  char crc[32];
  std::snprintf(crc, sizeof crc, "crc32 %08x\n", config::crc32(body));
  return body + crc;
}

SimTable::Saved decode_saved(const std::string& text, const std::string& where) {
  // The check sum first: a cut or damaged file is refused as such, not by its first odd field.
  const size_t crc_at = text.rfind("crc32 ");
  if (crc_at == std::string::npos || text.size() - crc_at != 15 || text.back() != '\n')
    throw std::invalid_argument(where + ": no check sum at the end (cut short?)");
  uint32_t crc = 0;
  const auto res =
      std::from_chars(text.data() + crc_at + 6, text.data() + text.size() - 1, crc, 16);
  if (res.ec != std::errc() || res.ptr != text.data() + text.size() - 1)
    throw std::invalid_argument(where + ": unreadable check sum");
  const std::string_view body(text.data(), crc_at);
  if (config::crc32(body) != crc)
    throw std::invalid_argument(where + ": check sum mismatch (the file is damaged)");
  std::string_view rest = body;
  const size_t first = std::min(rest.find('\n'), rest.size());
  if (rest.substr(0, first) != kStateFormat)
    throw std::invalid_argument(where + ": not a " + std::string(kStateFormat) + " file (starts '" +
                                std::string(rest.substr(0, std::min<size_t>(first, 40))) + "')");
  rest.remove_prefix(std::min(rest.size(), first + 1));
  SimTable::Saved s;
  s.epoch = field<uint32_t>(rest, "epoch", where);
  s.tick = field<uint64_t>(rest, "tick", where);
  s.model_seed = field<uint64_t>(rest, "model_seed", where);
  const int paused = field<int>(rest, "paused", where);
  if (paused != 0 && paused != 1) throw std::invalid_argument(where + ": paused: must be 0 or 1");
  s.paused = paused == 1;
  s.frame_index = field<uint64_t>(rest, "frame_index", where);
  s.next_frame_s = field<double>(rest, "next_frame_s", where);
  const size_t bytes = field<size_t>(rest, "state_bytes", where);
  if (bytes != rest.size())
    throw std::invalid_argument(where + ": the table state holds " + std::to_string(rest.size()) +
                                " bytes, the header says " + std::to_string(bytes));
  try {
    s.state = sim2d::decode_table_state(rest);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return s;
}

void save_state_file(const std::string& path, const SimTable::Saved& saved) {
  config::write_file_atomically(path, encode(saved), config::Sync::ProcessKillOnly);
}

std::optional<SimTable::Saved> load_state_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !ec) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the state file");
  std::stringstream ss;
  ss << in.rdbuf();
  return decode_saved(ss.str(), path);
}

}  // namespace foos::sim
