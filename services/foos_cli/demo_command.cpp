#include "demo_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>

#include "foos/service/validate.h"
#include "foos/sim2d/frames.h"
#include "foos/sim2d/table_config.h"
#include "foos/starkick/files.h"

namespace foos::cli {

starkick::Demonstration demonstration_from_samples(const std::vector<RodSample>& samples,
                                                   const std::string& rod,
                                                   const std::string& description,
                                                   const DemoTrimConfig& c) {
  std::vector<RodSample> s;
  s.reserve(samples.size());
  for (const RodSample& x : samples)
    if (s.empty() || x.t_s > s.back().t_s) s.push_back(x);
  if (s.size() < 2)
    throw std::invalid_argument("demonstration: " + std::to_string(s.size()) +
                                " rod samples, need at least 2");
  auto moved = [&](const RodSample& x, const RodSample& rest) {
    return std::abs(x.lateral_m - rest.lateral_m) > c.lateral_threshold_m ||
           std::abs(x.angle_rad - rest.angle_rad) > c.angle_threshold_rad;
  };
  size_t first = s.size(), last = 0;
  for (size_t i = 0; i < s.size(); ++i)
    if (moved(s[i], s.front())) {
      first = i;
      break;
    }
  for (size_t i = s.size(); i-- > 0;)
    if (moved(s[i], s.back())) {
      last = i;
      break;
    }
  if (first == s.size())
    throw std::invalid_argument("demonstration: the rod never moved (over " +
                                std::to_string(s.size()) + " samples)");
  // The motion starts one sample before it is first seen, and ends one after the last sample
  // away from the final rest; margin_s of rest on either side.
  size_t begin = first > 0 ? first - 1 : 0;
  size_t end = std::min(s.size() - 1, last + 1);
  while (begin > 0 && s[first].t_s - s[begin - 1].t_s <= c.margin_s + 1e-9) --begin;
  while (end + 1 < s.size() && s[end + 1].t_s - s[last].t_s <= c.margin_s + 1e-9) ++end;
  starkick::Demonstration d;
  d.description = description;
  d.rod = rod;
  for (size_t i = begin; i <= end; ++i) {
    d.t_s.push_back(s[i].t_s);
    d.lateral_m.push_back(s[i].lateral_m);
    d.angle_rad.push_back(s[i].angle_rad);
  }
  return starkick::normalised(std::move(d));
}

std::string demo_rod_id(const std::string& side, const std::string& role) {
  if (side != "home" && side != "away")
    throw std::invalid_argument("side '" + side + "': home or away");
  const std::string id = side + "." + role;
  if (sim2d::rod_index(id) < 0)
    throw std::invalid_argument("rod '" + role + "': goalie, defense, midfield or attack");
  return id;
}

DemoRecorder::DemoRecorder(bus::Participant& p, const std::string& table_id, const std::string& rod)
    : table_id_(table_id), rod_(sim2d::rod_index(rod)) {
  if (rod_ < 0) throw std::invalid_argument("rod '" + rod + "' is not a rod id");
  side_ = sim2d::rod_side(rod_);
  reader_.emplace(
      p, bus::kRodFeedbackTopic, [this](msg::RodFeedback&& m) { on_feedback(m); }, false,
      service::checked<msg::RodFeedback>(table_id));
}

void DemoRecorder::on_feedback(const msg::RodFeedback& m) {
  std::lock_guard lock(mutex_);
  const double t = m.time_s(), lateral = m.lateral_m()[rod_], angle = m.angle_rad()[rod_];
  samples_.push_back({t, sim2d::rod_value_to_side_frame(side_, lateral),
                      sim2d::rod_value_to_side_frame(side_, angle)});
}

std::vector<RodSample> DemoRecorder::samples() const {
  std::lock_guard lock(mutex_);
  return samples_;
}
size_t DemoRecorder::size() const {
  std::lock_guard lock(mutex_);
  return samples_.size();
}
uint64_t DemoRecorder::dropped() const {
  uint64_t n = 0;
  for (const bus::GuardCounts& g : bus::guard_counts())
    if (g.topic == bus::kRodFeedbackTopic) n += g.dropped_total();
  return n;
}

int save_recorded_demonstration(const std::vector<RodSample>& samples, const std::string& rod,
                                const std::string& description, const std::string& out) {
  starkick::Demonstration d;
  try {
    d = demonstration_from_samples(samples, rod, description);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "foos demo record: %s; nothing written to %s\n", e.what(), out.c_str());
    return kExitFailed;
  }
  try {
    starkick::save_demonstration(out, d);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foos demo record: %s\n", e.what());
    return kExitFailed;
  }
  double lo = 0, hi = 0, alo = 0, ahi = 0;
  for (size_t i = 0; i < d.t_s.size(); ++i) {
    lo = std::min(lo, d.lateral_m[i]), hi = std::max(hi, d.lateral_m[i]);
    alo = std::min(alo, d.angle_rad[i]), ahi = std::max(ahi, d.angle_rad[i]);
  }
  std::printf(
      "%s: %zu samples over %.3f s of %s (of %zu recorded); lateral %.1f..%.1f mm, "
      "angle %.2f..%.2f rad\n",
      out.c_str(), d.t_s.size(), d.t_s.back(), rod.c_str(), samples.size(), lo * 1000, hi * 1000,
      alo, ahi);
  return kExitOk;
}

namespace {

struct Options {
  std::string out, table_id = "table-1", side = "home", role = "attack", description, dds_profile;
  double seconds = 10;
};

std::string default_description(const std::string& rod, const std::string& table_id) {
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  return "recorded by foos demo record from " + table_id + "'s rod_feedback, " + rod + ", " + when;
}

int run(const Options& o) {
  std::string rod;
  try {
    rod = demo_rod_id(o.side, o.role);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "foos demo record: %s\n", e.what());
    return kExitBadInput;
  }
  bus::Shutdown::install();
  bus::Participant participant("foos-demo-record", o.dds_profile);
  DemoRecorder recorder(participant, o.table_id, rod);
  std::printf("recording %s of %s for %.1f s (Ctrl-C ends it early)\n", rod.c_str(),
              o.table_id.c_str(), o.seconds);
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.seconds);
  bool receiving = false;
  while (std::chrono::steady_clock::now() < end &&
         !bus::Shutdown::wait_for(std::chrono::milliseconds(10))) {
    // Discovery can take a few seconds: say when the readings start, so that the demonstrator
    // (or a script) starts moving the rod only then.
    if (!receiving && recorder.size() > 0) {
      receiving = true;
      std::printf("receiving rod_feedback of %s: move the rod now\n", o.table_id.c_str());
      std::fflush(stdout);
    }
  }
  const std::vector<RodSample> samples = recorder.samples();
  if (recorder.dropped())
    std::fprintf(stderr, "foos demo record: %llu invalid readings refused\n",
                 static_cast<unsigned long long>(recorder.dropped()));
  if (samples.empty()) {
    std::fprintf(stderr,
                 "foos demo record: no rod_feedback of table %s arrived (is foos-sim or the "
                 "table's driver running, on the same DDS domain?); nothing written\n",
                 o.table_id.c_str());
    return kExitFailed;
  }
  return save_recorded_demonstration(
      samples, rod, o.description.empty() ? default_description(rod, o.table_id) : o.description,
      o.out);
}

}  // namespace

Command add_demo_command(CLI::App& foos) {
  CLI::App* demo = foos.add_subcommand("demo", "slide-kick demonstrations (Star-Kick)");
  demo->require_subcommand(1);
  CLI::App* rec = demo->add_subcommand(
      "record", "record a demonstration from a table's rod_feedback (encoders or teleop)");
  auto o = std::make_shared<Options>();
  rec->add_option("out", o->out, "the demonstration file to write (.pb)")->required();
  rec->add_option("--table-id", o->table_id, "the table")->capture_default_str();
  rec->add_option("--side", o->side, "home or away")
      ->check(CLI::IsMember({"home", "away"}))
      ->capture_default_str();
  rec->add_option("--rod", o->role, "goalie, defense, midfield or attack")
      ->check(CLI::IsMember({"goalie", "defense", "midfield", "attack"}))
      ->capture_default_str();
  rec->add_option("--seconds", o->seconds, "how long to record (wall time)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  rec->add_option("--description", o->description, "what it is (default: where and when)");
  rec->add_option("--dds-profile", o->dds_profile, "Fast DDS XML profile file (see deploy/dds/)");
  // The parent's parsed() is what main() checks; the recording is its only subcommand.
  return {demo, [o] { return run(*o); }};
}

}  // namespace foos::cli
