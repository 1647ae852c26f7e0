// Which passes can get past an opponent from the forward pass's start: every open-loop sequence
// of N discrete decisions of the passer (9 per decision: lateral and rotation each -1, hold or
// +1; the receiver holds), tried after the opponent has had W decisions to settle, from K episode
// seeds. A sequence "passes" in an episode when the ball reaches the receiver's reach (the task's
// "received"); it is "blocked" when the opponent stops it. Prints how many sequences pass in
// 0..K of the K episodes and the best ones with the ball's speed and angle as the pass is made.
// usage: pass_search [--power P] [--opponent NAME] [--lesson L] [--length N] [--wait W]
//                    [--starts K] [--top T]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "foos/learning/forward_pass.h"
#include "foos/sim2d/table_config.h"

using foos::learning::Action;
using foos::learning::ForwardPassTask;
using foos::learning::StepResult;
using State = ForwardPassTask::State;

namespace {

constexpr const char* kUsage =
    "usage: pass_search [--power P] [--opponent NAME] [--lesson L] [--length N] [--wait W] "
    "[--starts K] [--top T]";

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "pass_search: %s\n%s\n", why.c_str(), kUsage);
  std::exit(2);
}

double number(const std::string& flag, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) usage(flag + ": not a number: " + text);
  return v;
}

int count(const std::string& flag, const char* text, int lo, int hi) {
  const double v = number(flag, text);
  if (v != std::floor(v) || v < lo || v > hi)
    usage(flag + " must be a whole number in [" + std::to_string(lo) + ", " +
          std::to_string(hi) + "], got " + text);
  return static_cast<int>(v);
}

// A decision's 9 choices as two characters: lateral (- toward the side frame's -y, . hold, +
// toward +y) and rotation (- back, . hold, + forward: a kick).
std::string spell(const std::vector<int>& seq) {
  static const char kSymbol[] = {'-', '.', '+'};
  std::string s;
  for (size_t i = 0; i < seq.size(); ++i) {
    if (i) s += ' ';
    s += kSymbol[seq[i] / 3];
    s += kSymbol[seq[i] % 3];
  }
  return s;
}

struct Result {
  std::vector<int> seq;
  int passed = 0, blocked = 0;
  double speed_mps = 0, angle_deg = 0;  // means over the passes made
};

}  // namespace

int main(int argc, char** argv) {
  ForwardPassTask::Config config;
  config.lesson = 4;
  config.opponent = "tracking";
  config.discrete_power.rotary = 0.5;
  int length = 3, wait = 40, starts = 5, top = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", kUsage);
      return 0;
    }
    if (i + 1 >= argc) usage("missing value after " + a);
    const char* v = argv[++i];
    if (a == "--power") {
      config.discrete_power.rotary = number(a, v);
    } else if (a == "--opponent") {
      config.opponent = v;
    } else if (a == "--lesson") {
      config.lesson = count(a, v, 0, ForwardPassTask::kLessons - 1);
    } else if (a == "--length") {
      length = count(a, v, 1, 5);
    } else if (a == "--wait") {
      wait = count(a, v, 0, 700);
    } else if (a == "--starts") {
      starts = count(a, v, 1, 1000);
    } else if (a == "--top") {
      top = count(a, v, 0, 100000);
    } else {
      usage("unknown argument " + a);
    }
  }
  const foos::sim2d::TableModel model =
      foos::sim2d::build_model(foos::sim2d::TableConfig::defaults());
  std::unique_ptr<ForwardPassTask> task;
  try {
    task = std::make_unique<ForwardPassTask>(model, config);  // refuses a bad power or opponent
  } catch (const std::exception& e) {
    usage(e.what());
  }
  const Action hold{{1, 1, 1, 1}, {}};
  int sequences = 1;
  for (int i = 0; i < length; ++i) sequences *= 9;
  std::vector<Result> results;
  results.reserve(sequences);
  for (int code = 0; code < sequences; ++code) {
    Result r;
    for (int i = 0, c = code; i < length; ++i, c /= 9) r.seq.push_back(c % 9);
    int measured = 0;
    for (int k = 0; k < starts; ++k) {
      task->reset(static_cast<uint64_t>(k));
      for (int i = 0; i < wait; ++i) task->step(hold);
      StepResult step;
      bool seen = false;
      // the sequence, then hold until the ball is received or the episode ends (2 s at most)
      for (int i = 0; i < length + 100 && !step.terminal && !step.truncated; ++i) {
        const int a = i < length ? r.seq[i] : 4;
        step = task->step({{a / 3, a % 3, 1, 1}, {}});
        if (!seen && task->pass_state() != State::Start) {
          seen = true;
          const auto& b = task->state().ball;
          r.speed_mps += std::hypot(b.vx_mps, b.vy_mps);
          r.angle_deg += std::atan2(std::abs(b.vy_mps), std::abs(b.vx_mps)) * 180 / M_PI;
          ++measured;
        }
        if (task->pass_state() == State::Received) break;
      }
      r.passed += task->pass_state() == State::Received;
      r.blocked += task->pass_state() == State::Blocked;
    }
    if (measured) r.speed_mps /= measured, r.angle_deg /= measured;
    results.push_back(r);
  }
  std::stable_sort(results.begin(), results.end(),
                   [](const Result& a, const Result& b) { return a.passed > b.passed; });
  std::printf("forward pass, lesson %d, opponent %s, rotary power %.2f: %d sequences of %d "
              "decisions after %d decisions of waiting, %d episode starts (seeds 0-%d)\n",
              config.lesson, config.lesson == 4 ? config.opponent.c_str() : task->opponent_name().c_str(), config.discrete_power.rotary,
              sequences, length, wait, starts, starts - 1);
  std::vector<int> histogram(starts + 1, 0);
  for (const Result& r : results) ++histogram[r.passed];
  for (int n = starts; n >= 0; --n)
    std::printf("  past the opponent in %d of %d starts: %d sequences\n", n, starts, histogram[n]);
  std::printf("best (lateral, rotation per decision: - . +):\n");
  for (int i = 0; i < top && i < sequences && results[i].passed > 0; ++i)
    std::printf("  %s   passed %d, blocked %d, ball %.2f m/s at %.1f deg\n",
                spell(results[i].seq).c_str(), results[i].passed, results[i].blocked,
                results[i].speed_mps, results[i].angle_deg);
  return 0;
}
