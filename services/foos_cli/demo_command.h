// `foos demo record OUT.pb --table-id T --side S --rod ROLE [--seconds N]`: a slide-kick
// demonstration (Star-Kick, paper 000) recorded from a table's rod_feedback topic: one rod's
// lateral position and angle over time, in its side's frame, trimmed to the motion and
// normalised to start at zero, written atomically as foos/starkick/files.h's Demonstration.
// The rod is moved by a person on a real table (its encoders) or by teleop (`foos teleop`).
#pragma once

#include <foos.h>
#include <foosPubSubTypes.h>

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "command.h"
#include "foos/bus/bus.h"
#include "foos/starkick/slide_kick.h"

namespace foos::cli {

// One encoder reading of the recorded rod, side frame.
struct RodSample {
  double t_s = 0, lateral_m = 0, angle_rad = 0;
};

// What counts as motion: a sample this far from the rod's rest at the start (first sample) or
// at the end (last sample). margin_s of rest is kept on either side of the motion.
struct DemoTrimConfig {
  double lateral_threshold_m = 0.001;
  double angle_threshold_rad = 0.02;
  double margin_s = 0.02;
};

// The demonstration of `samples` (time order; repeated or earlier times are skipped): trimmed
// to the motion, normalised (first sample at t = 0, lateral 0, angle 0). Throws
// std::invalid_argument when fewer than two samples remain or the rod never moved.
starkick::Demonstration demonstration_from_samples(const std::vector<RodSample>& samples,
                                                   const std::string& rod,
                                                   const std::string& description,
                                                   const DemoTrimConfig& config = {});

// The rod id of side ("home"/"away") and role ("goalie", ... "attack"), e.g. "home.attack";
// throws std::invalid_argument naming the bad word.
std::string demo_rod_id(const std::string& side, const std::string& role);

// Collects one rod's samples from rod_feedback (table frame on the topic, side frame here) on
// the participant's listener thread.
class DemoRecorder {
 public:
  DemoRecorder(bus::Participant& participant, const std::string& table_id, const std::string& rod);
  std::vector<RodSample> samples() const;
  size_t size() const;
  // Readings the reader's guard refused (not finite, out of range, malformed: the bus guard
  // with service::validate; other tables' are not for it and not counted here).
  uint64_t dropped() const;

 private:
  void on_feedback(const msg::RodFeedback& m);
  std::string table_id_;
  int rod_ = 0, side_ = 0;
  mutable std::mutex mutex_;
  std::vector<RodSample> samples_;
  // Last: no callback before the rest exists.
  std::optional<bus::Reader<msg::RodFeedback, msg::RodFeedbackPubSubType>> reader_;
};

// Builds the demonstration of a recorder's samples and writes it atomically; prints a line.
// Returns the exit code (kExitFailed with a message when nothing moved or the file fails).
int save_recorded_demonstration(const std::vector<RodSample>& samples, const std::string& rod,
                                const std::string& description, const std::string& out);

Command add_demo_command(CLI::App& foos);

}  // namespace foos::cli
