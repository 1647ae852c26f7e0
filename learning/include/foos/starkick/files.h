// Star-Kick files: a slide-kick demonstration and the learned state (lock parameters and
// slide-kick primitives), protobuf (learning/starkick.proto) behind a magic, length and CRC-32
// header, written atomically. A malformed file is refused with its path and the field at fault.
#pragma once

#include <stdexcept>
#include <string>

#include "foos/starkick/experiment.h"

namespace foos::starkick {

class StarKickFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr uint32_t kDemonstrationFormatVersion = 1;
inline constexpr uint32_t kLearnedStateFormatVersion = 1;

// The first problem of a demonstration ("angle_rad: 145 values, t_s has 146"), or "".
std::string check_demonstration(const Demonstration& d);

void save_demonstration(const std::string& path, const Demonstration& demo);
Demonstration load_demonstration(const std::string& path);

void save_learned_state(const std::string& path, const LearnedState& state);
LearnedState load_learned_state(const std::string& path);

}  // namespace foos::starkick
