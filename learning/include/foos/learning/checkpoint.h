// Trained-policy and training-checkpoint files: plain structs for the learner, protobuf on disk
// (learning/checkpoint.proto), written atomically so that a kill never leaves a torn file.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "foos/learning/hyperparameters.h"

namespace foos::learning {

// Thrown when a file cannot be written or read back; what() names the path.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr uint32_t kPolicyFormatVersion = 1;

// A dense MLP's shape and flat parameters: layer_sizes = [inputs, hidden..., outputs]; per layer
// the weights (outputs x inputs) then the biases, so parameters.size() = sum(out * (in + 1)).
struct NetworkParameters {
  std::vector<int> layer_sizes;
  Activation activation = Activation::kTanh;  // hidden layers; the output layer is linear
  std::vector<float> parameters;

  bool operator==(const NetworkParameters&) const = default;
};
// The parameter count of a dense MLP of these layer sizes (weights and biases).
size_t parameter_count(const std::vector<int>& layer_sizes);

// Running mean and variance of each observation; empty when normalisation is off.
struct ObservationNormalizer {
  double count = 0;  // observations seen
  std::vector<double> mean;
  std::vector<double> var;

  bool operator==(const ObservationNormalizer&) const = default;
};

// What it takes to act: everything `foos eval` and `foos-agent` need, nothing of training.
struct Policy {
  std::string task;  // Task::name(): "tick_tack", "dribble", ... (any learner's task)
  ActionSpace action_space = ActionSpace::Discrete;
  int observation_size = 0;
  std::vector<int> discrete_branches;  // choices per branch (3 each: -1, hold, +1); discrete
  int continuous_size = 0;             // Gaussian dimensions; continuous
  NetworkParameters policy_network;    // outputs: sum(discrete_branches) logits or the means
  NetworkParameters value_network;     // one output
  ObservationNormalizer normalizer;
  std::vector<float> log_std;    // continuous_size entries when continuous, else empty
  DiscretePower discrete_power;  // discrete: the level of the non-hold choices

  bool operator==(const Policy&) const = default;
};

// Adam's moments for one set of parameters; empty before the first update.
struct AdamState {
  std::vector<float> m;
  std::vector<float> v;
  uint64_t step = 0;  // updates applied

  bool operator==(const AdamState&) const = default;
};

// Everything needed to resume training where it stopped.
struct Checkpoint {
  Policy policy;
  AdamState policy_adam;  // the policy network's parameters, then log_std
  AdamState value_adam;
  uint64_t steps = 0;                // decision steps, all tables together
  uint64_t episodes = 0;             // episodes finished
  uint64_t updates = 0;              // PPO updates done
  std::string rng_state;             // the generators as their operator<< writes them
  std::string hyperparameters_yaml;  // to_yaml() of the run's Hyperparameters
  double wall_time_s = 0;            // training time spent so far
  // The curriculum's position (index into Hyperparameters::curriculum) when it was written; 0
  // without a curriculum. Files written before the field existed read 0.
  uint32_t lesson = 0;

  bool operator==(const Checkpoint&) const = default;
};

// The first inconsistency found ("policy_network.parameters: 10 values, the layer sizes need
// 12"), or "" when the shapes agree with each other.
std::string check_policy(const Policy& p);
std::string check_checkpoint(const Checkpoint& c);

// Writers refuse an inconsistent struct and throw CheckpointError on any I/O failure, leaving an
// existing file at `path` as it was. Readers refuse a file of the wrong kind, version, a
// truncated or corrupted one, with the path in the message.
void save_policy(const std::string& path, const Policy& policy);
void save_checkpoint(const std::string& path, const Checkpoint& checkpoint);
// Reads a policy file, or the policy inside a checkpoint file.
Policy load_policy(const std::string& path);
Checkpoint load_checkpoint(const std::string& path);

// The framing of every Foos protobuf file (policies, checkpoints, Star-Kick files): an 8-byte
// magic, the payload's length (uint64 LE) and its CRC-32 (uint32 LE), then the payload.
// Protobuf alone would accept a file cut at a field boundary as a valid, shorter message; the
// length and CRC refuse it.
std::string frame(std::string_view magic, std::string_view payload);
// The payload of `bytes`, read from `path`, when its magic is one of `accepted` (`found_magic`
// receives which). Throws CheckpointError naming the path for a short file, a foreign or
// unsupported magic (`kind` names the expected file, "Foos policy"), a truncated, padded or
// corrupted payload.
std::string_view unframe(const std::string& path, std::string_view bytes,
                         const std::vector<std::string_view>& accepted, const std::string& kind,
                         std::string_view* found_magic = nullptr);
// The whole file; throws CheckpointError naming the path when it cannot be opened or read.
std::string read_file_bytes(const std::string& path);

// config::write_file_atomically (durable), its failures thrown as CheckpointError: on failure
// `path` is untouched.
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace foos::learning
