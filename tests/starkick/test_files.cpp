// Star-Kick files: a demonstration and a learned state round-trip; malformed ones are refused
// with the path and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "foos/starkick/files.h"

namespace foos::starkick {
namespace {

std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("foos_starkick_" + name)).string();
}

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const StarKickFileError& e) {
    return e.what();
  }
  return "";
}

TEST(DemonstrationFile, RoundTrips) {
  const Demonstration d = synthesise_human_slide_kick();
  const std::string path = temp("demo.pb");
  save_demonstration(path, d);
  EXPECT_EQ(load_demonstration(path), d);
}

TEST(DemonstrationFile, MalformedOnesAreRefusedNamingPathAndField) {
  Demonstration d = synthesise_human_slide_kick();
  d.angle_rad.pop_back();
  const std::string path = temp("bad_demo.pb");
  std::string e = refusal([&] { save_demonstration(path, d); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("angle_rad: 145 values, t_s has 146"), std::string::npos) << e;

  d = synthesise_human_slide_kick();
  d.t_s[10] = d.t_s[9];
  EXPECT_NE(check_demonstration(d).find("t_s[10]: times must increase"), std::string::npos);

  save_demonstration(path, synthesise_human_slide_kick());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& b) { std::ofstream(path, std::ios::binary) << b; };
  write(bytes.substr(0, bytes.size() - 7));
  EXPECT_NE(refusal([&] { load_demonstration(path); }).find("truncated"), std::string::npos);
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x20;
  write(flipped);
  EXPECT_NE(refusal([&] { load_demonstration(path); }).find("CRC-32"), std::string::npos);
  write("not a demonstration at all");
  EXPECT_NE(refusal([&] { load_demonstration(path); }).find("FOOSDEM1"), std::string::npos);
  EXPECT_NE(refusal([&] { load_demonstration(temp("missing.pb")); }).find("cannot open"),
            std::string::npos);
}

TEST(LearnedStateFile, RoundTripsAndIsNotADemonstration) {
  LearnedState s;
  s.lock.a_w_rad = 1.1;
  s.lock.x_w_m = 0.05;
  s.lock.trials = 7;
  s.lock.locks = 5;
  s.lock.has_best = true;
  s.lock.best_a_l_rad = 1.03;
  s.lock.best_x_l_m = 0.048;
  s.lock.locks_per_set[{1, -2}] = 3;
  s.slide_kick.lateral.steps = {{0.1, 0.05}, {0.3, 0.0}};
  s.slide_kick.lateral.end_s = 0.7;
  s.slide_kick.rotary.steps = {{0.48, 1.0}};
  s.slide_kick.rotary.end_s = 0.6;
  s.slide_kick.trials = 4;
  s.demonstration_description = "test";
  const std::string path = temp("learned.pb");
  save_learned_state(path, s);
  const LearnedState r = load_learned_state(path);
  EXPECT_EQ(r.lock.a_w_rad, 1.1);
  EXPECT_EQ(r.lock.locks_per_set.at({1, -2}), 3);
  EXPECT_EQ(r.slide_kick.lateral.steps.size(), 2u);
  EXPECT_EQ(r.slide_kick.rotary.steps[0].u, 1.0);
  EXPECT_EQ(r.slide_kick.trials, 4);
  EXPECT_NE(refusal([&] { load_demonstration(path); }).find("FOOSDEM1"), std::string::npos);
}

}  // namespace
}  // namespace foos::starkick
