#include "foos/learning/checkpoint.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <utility>

#include "checkpoint.pb.h"
#include "foos/config/files.h"
#include "foos/config/yaml_config.h"

namespace foos::learning {

namespace {

constexpr std::string_view kPolicyMagic = "FOOSPOL1";
constexpr std::string_view kCheckpointMagic = "FOOSCKP1";
constexpr size_t kMagicSize = 8;
// magic, payload length (uint64 LE), CRC-32 of the payload (uint32 LE). Protobuf alone would
// accept a file cut at a field boundary as a valid, shorter message; the length and CRC refuse it.
constexpr size_t kHeaderSize = kMagicSize + 8 + 4;

using config::crc32;

void put_le(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
uint64_t get_le(std::string_view in, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{static_cast<unsigned char>(in[i])} << (8 * i);
  return v;
}

std::string errno_text() {
  return std::strerror(errno);
}

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw CheckpointError(path + ": " + reason);
}

// ---- struct <-> protobuf ----

pb::ActionSpace to_pb(ActionSpace a) {
  return a == ActionSpace::Discrete ? pb::DISCRETE : pb::CONTINUOUS;
}
pb::Activation to_pb(Activation a) {
  return a == Activation::kTanh ? pb::TANH : pb::RELU;
}

template <typename T, typename Repeated>
std::vector<T> to_vector(const Repeated& r) {
  return std::vector<T>(r.begin(), r.end());
}
template <typename Repeated, typename T>
void assign(Repeated* r, const std::vector<T>& v) {
  r->Clear();
  r->Reserve(static_cast<int>(v.size()));
  for (const T& x : v) r->Add(x);
}

void to_pb(const NetworkParameters& n, pb::Network* out) {
  std::vector<uint32_t> sizes(n.layer_sizes.begin(), n.layer_sizes.end());
  assign(out->mutable_layer_sizes(), sizes);
  out->set_activation(to_pb(n.activation));
  assign(out->mutable_parameters(), n.parameters);
}

void to_pb(const Policy& p, pb::Policy* out) {
  out->set_format_version(kPolicyFormatVersion);
  out->set_task(p.task);
  out->set_action_space(to_pb(p.action_space));
  out->set_observation_size(static_cast<uint32_t>(p.observation_size));
  std::vector<uint32_t> branches(p.discrete_branches.begin(), p.discrete_branches.end());
  assign(out->mutable_discrete_branches(), branches);
  out->set_continuous_size(static_cast<uint32_t>(p.continuous_size));
  to_pb(p.policy_network, out->mutable_policy_network());
  to_pb(p.value_network, out->mutable_value_network());
  pb::Normalizer* norm = out->mutable_observation_normalizer();
  norm->set_count(p.normalizer.count);
  assign(norm->mutable_mean(), p.normalizer.mean);
  assign(norm->mutable_var(), p.normalizer.var);
  assign(out->mutable_log_std(), p.log_std);
  out->set_discrete_lateral_power(p.discrete_power.lateral);
  out->set_discrete_rotary_power(p.discrete_power.rotary);
}

void to_pb(const AdamState& a, pb::AdamState* out) {
  assign(out->mutable_m(), a.m);
  assign(out->mutable_v(), a.v);
  out->set_step(a.step);
}

// Sizes in the file are uint32; anything beyond int's range is a corrupted file.
std::vector<int> to_sizes(const google::protobuf::RepeatedField<uint32_t>& r,
                          const std::string& path, const std::string& field) {
  std::vector<int> out;
  for (uint32_t v : r) {
    if (v > 1u << 30) fail(path, field + ": size " + std::to_string(v) + " is out of range");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

NetworkParameters from_pb(const pb::Network& n, const std::string& path, const std::string& field) {
  NetworkParameters out;
  out.layer_sizes = to_sizes(n.layer_sizes(), path, field + ".layer_sizes");
  switch (n.activation()) {
    case pb::TANH:
      out.activation = Activation::kTanh;
      break;
    case pb::RELU:
      out.activation = Activation::kRelu;
      break;
    default:
      fail(path, field + ".activation: unknown value " + std::to_string(n.activation()));
  }
  out.parameters = to_vector<float>(n.parameters());
  return out;
}

Policy from_pb(const pb::Policy& p, const std::string& path) {
  if (p.format_version() != kPolicyFormatVersion)
    fail(path, "policy format version " + std::to_string(p.format_version()) +
                   ", this build reads version " + std::to_string(kPolicyFormatVersion));
  Policy out;
  out.task = p.task();
  switch (p.action_space()) {
    case pb::DISCRETE:
      out.action_space = ActionSpace::Discrete;
      break;
    case pb::CONTINUOUS:
      out.action_space = ActionSpace::Continuous;
      break;
    default:
      fail(path, "action_space: unknown value " + std::to_string(p.action_space()));
  }
  if (p.observation_size() > 1u << 30 || p.continuous_size() > 1u << 30)
    fail(path, "observation or action size out of range");
  out.observation_size = static_cast<int>(p.observation_size());
  out.discrete_branches = to_sizes(p.discrete_branches(), path, "discrete_branches");
  out.continuous_size = static_cast<int>(p.continuous_size());
  out.policy_network = from_pb(p.policy_network(), path, "policy_network");
  out.value_network = from_pb(p.value_network(), path, "value_network");
  out.normalizer.count = p.observation_normalizer().count();
  out.normalizer.mean = to_vector<double>(p.observation_normalizer().mean());
  out.normalizer.var = to_vector<double>(p.observation_normalizer().var());
  out.log_std = to_vector<float>(p.log_std());
  // 0: a file from before the power levels existed, which played at full power.
  out.discrete_power.lateral = p.discrete_lateral_power() == 0 ? 1.0 : p.discrete_lateral_power();
  out.discrete_power.rotary = p.discrete_rotary_power() == 0 ? 1.0 : p.discrete_rotary_power();
  return out;
}

AdamState from_pb(const pb::AdamState& a) {
  return AdamState{to_vector<float>(a.m()), to_vector<float>(a.v()), a.step()};
}

std::string describe_magic(std::string_view m) {
  std::string s;
  for (char c : m) s += (c >= 32 && c < 127) ? c : '?';
  return "'" + s + "'";
}

template <typename Message>
void parse(const std::string& path, std::string_view payload, Message* out) {
  if (!out->ParseFromArray(payload.data(), static_cast<int>(payload.size())))
    fail(path, "corrupted: the payload is not a valid message");
}

std::string check_adam(const AdamState& a, size_t expected, const std::string& field) {
  if (a.m.size() != a.v.size())
    return field + ": m has " + std::to_string(a.m.size()) + " values, v " +
           std::to_string(a.v.size());
  if (!a.m.empty() && a.m.size() != expected)
    return field + ": " + std::to_string(a.m.size()) + " moments for " + std::to_string(expected) +
           " parameters";
  return "";
}

std::string check_network(const NetworkParameters& n, int inputs, int outputs,
                          const std::string& field) {
  if (n.layer_sizes.size() < 2) return field + ".layer_sizes: needs at least inputs and outputs";
  for (size_t i = 0; i < n.layer_sizes.size(); ++i)
    if (n.layer_sizes[i] < 1)
      return field + ".layer_sizes[" + std::to_string(i) + "]: must be >= 1, got " +
             std::to_string(n.layer_sizes[i]);
  if (n.layer_sizes.front() != inputs)
    return field + ".layer_sizes: " + std::to_string(n.layer_sizes.front()) +
           " inputs, the observation has " + std::to_string(inputs);
  if (n.layer_sizes.back() != outputs)
    return field + ".layer_sizes: " + std::to_string(n.layer_sizes.back()) + " outputs, needs " +
           std::to_string(outputs);
  const size_t count = parameter_count(n.layer_sizes);
  if (n.parameters.size() != count)
    return field + ".parameters: " + std::to_string(n.parameters.size()) +
           " values, the layer sizes need " + std::to_string(count);
  return "";
}

void save(const std::string& path, std::string_view magic,
          const google::protobuf::MessageLite& message) {
  std::string payload;
  if (!message.SerializeToString(&payload)) fail(path, "cannot serialise the message");
  write_file_atomically(path, frame(magic, payload));
}

}  // namespace

// ---- framing ----

std::string frame(std::string_view magic, std::string_view payload) {
  if (magic.size() != kMagicSize)
    throw std::invalid_argument("frame: the magic must be 8 bytes, got " +
                                std::to_string(magic.size()));
  std::string out(magic);
  put_le(out, payload.size(), 8);
  put_le(out, crc32(payload), 4);
  out += payload;
  return out;
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open: " + errno_text());
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "cannot read: " + errno_text());
  return bytes;
}

std::string_view unframe(const std::string& path, std::string_view bytes,
                         const std::vector<std::string_view>& accepted, const std::string& kind,
                         std::string_view* found_magic) {
  if (bytes.size() < kHeaderSize)
    fail(path, "truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                   std::to_string(kHeaderSize) + "-byte header of a " + kind + " file");
  const std::string_view magic = bytes.substr(0, kMagicSize);
  std::string_view found;
  for (std::string_view a : accepted)
    if (magic == a) found = a;
  if (found.empty()) {
    for (std::string_view a : accepted)
      if (magic.substr(0, kMagicSize - 1) == a.substr(0, kMagicSize - 1))
        fail(path, "file format " + describe_magic(magic) + " is not supported (this build reads " +
                       describe_magic(a) + ")");
    std::string expected;
    for (std::string_view a : accepted)
      expected += (expected.empty() ? "" : " or ") + describe_magic(a);
    fail(path, "not a " + kind + " file: it starts with " + describe_magic(magic) + ", expected " +
                   expected);
  }
  const uint64_t length = get_le(bytes.substr(kMagicSize, 8), 8);
  const uint32_t crc = static_cast<uint32_t>(get_le(bytes.substr(kMagicSize + 8, 4), 4));
  const std::string_view payload = bytes.substr(kHeaderSize);
  if (payload.size() < length)
    fail(path, "truncated: the header announces " + std::to_string(length) +
                   " bytes of payload, the file holds " + std::to_string(payload.size()));
  if (payload.size() > length)
    fail(path, "corrupted: " + std::to_string(payload.size() - length) +
                   " unexpected bytes after the payload");
  if (crc32(payload) != crc) fail(path, "corrupted: the payload's CRC-32 does not match");
  if (found_magic) *found_magic = found;
  return payload;
}

size_t parameter_count(const std::vector<int>& layer_sizes) {
  size_t n = 0;
  for (size_t i = 1; i < layer_sizes.size(); ++i)
    n += static_cast<size_t>(layer_sizes[i]) * (static_cast<size_t>(layer_sizes[i - 1]) + 1);
  return n;
}

std::string check_policy(const Policy& p) {
  if (p.task.empty()) return "task: must not be empty";
  if (p.observation_size < 1)
    return "observation_size: must be >= 1, got " + std::to_string(p.observation_size);
  int outputs = 0;
  if (p.action_space == ActionSpace::Discrete) {
    if (p.discrete_branches.empty()) return "discrete_branches: a discrete policy needs branches";
    for (size_t i = 0; i < p.discrete_branches.size(); ++i) {
      if (p.discrete_branches[i] < 2)
        return "discrete_branches[" + std::to_string(i) + "]: must be >= 2, got " +
               std::to_string(p.discrete_branches[i]);
      outputs += p.discrete_branches[i];
    }
    if (p.continuous_size != 0) return "continuous_size: must be 0 for a discrete policy";
    if (!p.log_std.empty()) return "log_std: must be empty for a discrete policy";
    for (auto [name, v] : {std::pair{"discrete_lateral_power", p.discrete_power.lateral},
                           std::pair{"discrete_rotary_power", p.discrete_power.rotary}}) {
      if (!valid_power_level(v))
        return std::string(name) + ": must be in (0, 1], got " + config::format_number(v);
    }
  } else {
    if (p.continuous_size < 1)
      return "continuous_size: must be >= 1, got " + std::to_string(p.continuous_size);
    if (!p.discrete_branches.empty())
      return "discrete_branches: must be empty for a continuous policy";
    if (p.log_std.size() != static_cast<size_t>(p.continuous_size))
      return "log_std: " + std::to_string(p.log_std.size()) + " values for " +
             std::to_string(p.continuous_size) + " continuous actions";
    outputs = p.continuous_size;
  }
  if (auto e = check_network(p.policy_network, p.observation_size, outputs, "policy_network");
      !e.empty())
    return e;
  if (auto e = check_network(p.value_network, p.observation_size, 1, "value_network"); !e.empty())
    return e;
  const ObservationNormalizer& n = p.normalizer;
  if (n.mean.size() != n.var.size())
    return "normalizer: " + std::to_string(n.mean.size()) + " means, " +
           std::to_string(n.var.size()) + " variances";
  if (!n.mean.empty() && n.mean.size() != static_cast<size_t>(p.observation_size))
    return "normalizer: " + std::to_string(n.mean.size()) + " means for " +
           std::to_string(p.observation_size) + " observations";
  if (!(n.count >= 0)) return "normalizer.count: must be >= 0";
  return "";
}

std::string check_checkpoint(const Checkpoint& c) {
  if (auto e = check_policy(c.policy); !e.empty()) return "policy." + e;
  if (auto e = check_adam(c.policy_adam,
                          c.policy.policy_network.parameters.size() + c.policy.log_std.size(),
                          "policy_adam");
      !e.empty())
    return e;
  return check_adam(c.value_adam, c.policy.value_network.parameters.size(), "value_adam");
}

void save_policy(const std::string& path, const Policy& policy) {
  if (auto e = check_policy(policy); !e.empty()) fail(path, "refusing to save: " + e);
  pb::Policy message;
  to_pb(policy, &message);
  save(path, kPolicyMagic, message);
}

void save_checkpoint(const std::string& path, const Checkpoint& c) {
  if (auto e = check_checkpoint(c); !e.empty()) fail(path, "refusing to save: " + e);
  pb::Checkpoint message;
  message.set_format_version(kPolicyFormatVersion);
  to_pb(c.policy, message.mutable_policy());
  to_pb(c.policy_adam, message.mutable_policy_adam());
  to_pb(c.value_adam, message.mutable_value_adam());
  message.set_steps(c.steps);
  message.set_episodes(c.episodes);
  message.set_updates(c.updates);
  message.set_rng_state(c.rng_state);
  message.set_hyperparameters_yaml(c.hyperparameters_yaml);
  message.set_wall_time_s(c.wall_time_s);
  message.set_lesson(c.lesson);
  save(path, kCheckpointMagic, message);
}

Policy load_policy(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  std::string_view magic;
  const std::string_view payload =
      unframe(path, bytes, {kPolicyMagic, kCheckpointMagic}, "Foos policy", &magic);
  Policy policy;
  if (magic == kPolicyMagic) {
    pb::Policy message;
    parse(path, payload, &message);
    policy = from_pb(message, path);
  } else {
    pb::Checkpoint message;
    parse(path, payload, &message);
    policy = from_pb(message.policy(), path);
  }
  if (auto e = check_policy(policy); !e.empty()) fail(path, "inconsistent: " + e);
  return policy;
}

Checkpoint load_checkpoint(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  const std::string_view payload = unframe(path, bytes, {kCheckpointMagic}, "Foos checkpoint");
  pb::Checkpoint message;
  parse(path, payload, &message);
  if (message.format_version() != kPolicyFormatVersion)
    fail(path, "checkpoint format version " + std::to_string(message.format_version()) +
                   ", this build reads version " + std::to_string(kPolicyFormatVersion));
  Checkpoint c;
  c.policy = from_pb(message.policy(), path);
  c.policy_adam = from_pb(message.policy_adam());
  c.value_adam = from_pb(message.value_adam());
  c.steps = message.steps();
  c.episodes = message.episodes();
  c.updates = message.updates();
  c.rng_state = message.rng_state();
  c.hyperparameters_yaml = message.hyperparameters_yaml();
  c.wall_time_s = message.wall_time_s();
  c.lesson = message.lesson();
  if (auto e = check_checkpoint(c); !e.empty()) fail(path, "inconsistent: " + e);
  return c;
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  try {
    config::write_file_atomically(path, bytes);
  } catch (const config::FileWriteError& e) {
    throw CheckpointError(e.what());
  }
}

}  // namespace foos::learning
