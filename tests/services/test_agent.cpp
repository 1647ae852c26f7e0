// foos-agent and `foos eval` as real processes: a trained policy (here a small hand-made one,
// saved as a policy file) plays tick-tack over DDS in lockstep (foos-sim, foos-control,
// foos-agent), its rod commands move the rod, and its decisions are PolicyRunner's on the same
// observations; a bad policy file or a table state with NaN is refused, never acted on.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <sstream>

#include "child_process.h"
#include "foos/bus/bus.h"
#include "foos/learning/policy_runner.h"
#include "foos/recording/recording.h"
#include "foos/service/convert.h"

namespace foos {
namespace {

using namespace std::chrono_literals;
using testing::bin;
using testing::ChildProcess;
using testing::eventually;

// A tick-tack policy (12 observations, one rod: two ternary branches) with random weights large
// enough that its greedy actions change with the observation, and a normaliser.
learning::Policy random_policy(uint64_t seed, learning::DiscretePower power = {}) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.f, 1.f);
  learning::Policy p;
  p.task = "tick_tack";
  p.action_space = learning::ActionSpace::Discrete;
  p.observation_size = 12;
  p.discrete_branches = {3, 3};
  p.discrete_power = power;
  p.policy_network.layer_sizes = {12, 16, 6};
  p.policy_network.parameters.resize(learning::parameter_count({12, 16, 6}));
  for (float& v : p.policy_network.parameters) v = n(rng);
  p.value_network.layer_sizes = {12, 1};
  p.value_network.parameters.assign(13, 0.f);
  p.normalizer.count = 100;
  for (int i = 0; i < 12; ++i) {
    // ball x, y around 0 +- 0.1 m; rod lateral +- 0.03 m; angle +- 1 rad
    const int k = i % 4;
    p.normalizer.mean.push_back(k == 0 ? -0.075 : 0.0);
    p.normalizer.var.push_back(k == 0 ? 0.01 : k == 1 ? 0.04 : k == 2 ? 0.001 : 1.0);
  }
  return p;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

int run(const std::string& args, std::string* output) {
  FILE* p = popen((bin("foos") + " " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) *output += buf;
  const int status = p ? pclose(p) : -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class Agent : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_test_folder("agent");
    policy_ = dir_ + "/tick_tack.pb";
    learning::save_policy(policy_, random_policy(7));
  }
  std::string log(const std::string& name) const { return dir_ + "/" + name + ".log"; }
  void plays_tick_tack(const std::string& side, learning::DiscretePower power = {});
  std::string dir_, policy_;
};

// The test's view of the bus: home midfield positions of every table state, the agent's rod
// commands, and a writer for table states of its own.
struct Bus {
  explicit Bus(int side = 0) : side(side) {}
  int side;
  bus::Participant p{"test"};
  std::mutex mutex;
  std::vector<std::pair<double, double>> midfield;  // lateral, angle
  std::vector<msg::TableState> states;
  std::vector<msg::RodCommands> commands;
  std::map<std::string, msg::Diagnostics> diagnostics;
  bus::Reader<msg::TableState, msg::TableStatePubSubType> state_reader{
      p, bus::kTableStateTopic, [this](msg::TableState&& m) {
        std::lock_guard l(mutex);
        if (m.table_id() != "t1") return;
        const auto& rod = m.rods()[side * 4 + 2];
        midfield.emplace_back(rod.lateral().position(), rod.rotary().position());
        states.push_back(std::move(m));
      }};
  bus::Reader<msg::RodCommands, msg::RodCommandsPubSubType> command_reader{
      p, bus::rod_command_topic(side), [this](msg::RodCommands&& m) {
        std::lock_guard l(mutex);
        commands.push_back(std::move(m));
      }};
  bus::Reader<msg::Diagnostics, msg::DiagnosticsPubSubType> diag_reader{
      p, bus::kDiagnosticsTopic, [this](msg::Diagnostics&& m) {
        std::lock_guard l(mutex);
        diagnostics[m.process()] = std::move(m);
      }};
};

void Agent::plays_tick_tack(const std::string& side, learning::DiscretePower power) {
  const int s = side == "home" ? 0 : 1;
  learning::save_policy(policy_, random_policy(7, power));
  Bus b(s);
  ChildProcess control({bin("foos-control"), "--table-id", "t1", "--side", side},
                       log("control-" + side));
  ChildProcess agent(
      {bin("foos-agent"), "--table-id", "t1", "--side", side, "--policy", policy_,
       "--reset-episodes", "--episode-s", "1", "--log-actions", dir_ + "/actions-" + side + ".csv"},
      log("agent-" + side));
  // The simulator waits for the control, the agent and two table_state readers; the test's
  // reader of the agent's commands must have matched too before the table runs.
  ASSERT_TRUE(b.command_reader.wait_for_writers(1, 20000ms)) << agent.output();
  ChildProcess sim({bin("foos-sim"), "--table-id", "t1", "--clock", "lockstep", "--duration-s", "3",
                    "--wait-agents", "1", "--wait-players", "1", "--wait-readers", "2"},
                   log("sim-" + side));
  ASSERT_EQ(sim.wait(60s), 0) << sim.output() << agent.output();
  agent.kill(SIGINT);
  control.kill(SIGINT);
  EXPECT_EQ(agent.wait(), 0) << agent.output();
  EXPECT_EQ(control.wait(), 0) << control.output();
  const std::string out = agent.output();
  EXPECT_NE(out.find("stopped after"), std::string::npos) << out;

  // Its decisions, as logged: PolicyRunner's on the same observations.
  const auto rows = read_csv(dir_ + "/actions-" + side + ".csv");
  ASSERT_GT(rows.size(), 100u) << out;  // 3 s of 20 ms decisions, less the resets
  ASSERT_EQ(rows[0].size(), 2u + 12u + 2u);
  learning::PolicyRunner runner(random_policy(7, power));
  int moving = 0, side_frame = 0;
  for (size_t r = 1; r < rows.size(); ++r) {
    std::vector<float> obs;
    for (int i = 0; i < 12; ++i) obs.push_back(std::strtof(rows[r][2 + i].c_str(), nullptr));
    const learning::Action a = runner.act(obs);
    ASSERT_EQ(a.discrete, std::vector<int>({std::stoi(rows[r][14]), std::stoi(rows[r][15])}))
        << "row " << r;
    moving += a.discrete[0] != 1;
    // In the side frame the ball is in front of or behind the own midfield, at x = -0.075,
    // on either side.
    side_frame += std::abs(obs[8] + 0.075f) < 0.06f;
  }
  EXPECT_GT(side_frame, static_cast<int>(rows.size()) / 2);
  EXPECT_GT(moving, 10);

  std::lock_guard l(b.mutex);
  // Its commands arrived, one per decision tick, for the midfield only, each axis holding or
  // driven at the policy's power level.
  ASSERT_GT(b.commands.size(), 100u);
  int sliding = 0;  // discrete commands driving the lateral axis
  for (const auto& c : b.commands) {
    EXPECT_EQ(c.agent_id(), "foos-agent." + side);
    ASSERT_EQ(c.rods().size(), 1u);
    EXPECT_EQ(c.rods()[0].role(), 2);
    if (c.rods()[0].mode() != static_cast<uint8_t>(control::Mode::Discrete)) continue;
    const double l = std::abs(c.rods()[0].lateral()), r = std::abs(c.rods()[0].rotary());
    EXPECT_TRUE(l == 0 || l == power.lateral) << l;
    EXPECT_TRUE(r == 0 || r == power.rotary) << r;
    sliding += l != 0;
  }
  EXPECT_GT(sliding, 10);  // as many as the logged decisions that move (above)
  // The rod moved, and the resets put the ball along it (within a figure's reach of the side's
  // midfield, x = -0.075 home, +0.075 away).
  double lo = 1e9, hi = -1e9, alo = 1e9, ahi = -1e9;
  for (const auto& [lateral, angle] : b.midfield) {
    lo = std::min(lo, lateral), hi = std::max(hi, lateral);
    alo = std::min(alo, angle), ahi = std::max(ahi, angle);
  }
  EXPECT_GT(hi - lo, 0.01) << lo << " " << hi;
  EXPECT_GT(ahi - alo, 0.3) << alo << " " << ahi;
  int near_rod = 0;
  for (const auto& st : b.states)
    near_rod += st.ball().in_play() && std::abs(st.ball().x_m() - (s == 0 ? -0.075 : 0.075)) < 0.06;
  EXPECT_GT(near_rod, 50);
  EXPECT_NE(sim.output().find("reset by foos-agent." + side), std::string::npos) << sim.output();
}

TEST_F(Agent, PlaysTickTackInLockstepWithThePolicyRunnersDecisions) {
  plays_tick_tack("home");
}

// The same policy on the away side: it sees and commands its side frame, here at the power
// levels the policy was trained with (paper 001's power level dial).
TEST_F(Agent, PlaysTheAwaySideInItsSideFrameAtThePolicysPowerLevels) {
  plays_tick_tack("away", {0.8, 0.5});
}

// A table state with NaN is refused by the agent's guard as it arrives (service::validate):
// counted, logged, never decided on nor answered (a forged tick gets no answer); the states
// around it are answered as usual.
TEST_F(Agent, TableStateWithNanIsRefusedOnArrivalCountedAndNeverAnswered) {
  Bus b;
  bus::Writer<msg::TableState, msg::TableStatePubSubType> states(b.p, bus::kTableStateTopic);
  ChildProcess agent({bin("foos-agent"), "--table-id", "t1", "--side", "home", "--policy", policy_},
                     log("agent_nan"));
  ASSERT_TRUE(states.wait_for_readers(2, 10000ms)) << agent.output();  // the agent and ours
  ASSERT_TRUE(b.command_reader.wait_for_writers(1, 10000ms)) << agent.output();
  msg::TableState m;
  m.table_id("t1");
  m.ball().x_m(-0.05);
  m.ball().in_play(true);
  uint64_t tick = 0;
  const auto write = [&](bool nan) {
    m.tick(tick);
    m.time_s(tick * 0.01);
    m.rods()[2].lateral().position(nan ? std::nan("") : 0.0);
    states.write(m);
    tick += 2;
    std::this_thread::sleep_for(20ms);
  };
  // Our reader of commands matched the agent's writer, but the agent's writer may match our
  // reader a moment later and a volatile writer's samples before that are nobody's: finite
  // states until one command has come back, so that the whole loop is known to be connected.
  ASSERT_TRUE(eventually(
      [&] {
        write(false);
        std::lock_guard l(b.mutex);
        return !b.commands.empty();
      },
      10s))
      << agent.output();
  size_t before = 0;
  {
    std::lock_guard l(b.mutex);
    before = b.commands.size();
  }
  const uint64_t nan_tick = tick + 10;
  while (tick < nan_tick + 10) write(tick == nan_tick);
  // One answer per finite state: 5, then (not the NaN one) 4.
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard l(b.mutex);
        return b.commands.size() >= before + 9;
      },
      5s))
      << agent.output();
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard l(b.mutex);
        auto it = b.diagnostics.find("foos-agent.home");
        if (it == b.diagnostics.end() || it->second.dropped() != 1) return false;
        for (const msg::TopicGuard& g : it->second.guards())
          if (g.topic() == bus::kTableStateTopic)
            for (const msg::DropKind& k : g.dropped())
              if (k.kind() == "not finite" && k.count() == 1) return true;
        return false;
      },
      5s))
      << agent.output();
  {
    std::lock_guard l(b.mutex);
    EXPECT_EQ(b.commands.size(), before + 9);
    for (const auto& c : b.commands) EXPECT_NE(c.tick(), nan_tick) << "the NaN tick answered";
  }
  EXPECT_TRUE(agent.running());
  agent.kill(SIGINT);
  EXPECT_EQ(agent.wait(), 0);
  EXPECT_NE(agent.output().find("foos/table_state: not finite: rod lateral position"),
            std::string::npos)
      << agent.output();
}

TEST_F(Agent, BadPolicyFileEndsItWithTheFilesName) {
  const std::string bad = dir_ + "/corrupt.pb";
  std::ofstream(bad) << "FOOSPOL1 and then nonsense";
  ChildProcess corrupt({bin("foos-agent"), "--side", "home", "--policy", bad}, log("corrupt"));
  EXPECT_EQ(corrupt.wait(), 2) << corrupt.output();
  EXPECT_NE(corrupt.output().find(bad), std::string::npos) << corrupt.output();
  const std::string missing = dir_ + "/missing.pb";
  ChildProcess none({bin("foos-agent"), "--side", "away", "--policy", missing}, log("missing"));
  EXPECT_EQ(none.wait(), 2) << none.output();
  EXPECT_NE(none.output().find(missing), std::string::npos) << none.output();
}

// A policy for `task` (observation_size inputs, two ternary branches per rod) with random
// weights and a unit normaliser: its greedy actions change with the observation.
learning::Policy random_task_policy(const std::string& task, int observation_size, int rods) {
  learning::Policy p = random_policy(11);
  p.task = task;
  p.observation_size = observation_size;
  p.discrete_branches.assign(2 * rods, 3);
  p.policy_network.layer_sizes = {observation_size, 16, 6 * rods};
  std::mt19937_64 rng(11);
  std::normal_distribution<float> n(0.f, 1.f);
  p.policy_network.parameters.resize(learning::parameter_count(p.policy_network.layer_sizes));
  for (float& v : p.policy_network.parameters) v = n(rng);
  p.value_network.layer_sizes = {observation_size, 1};
  p.value_network.parameters.assign(observation_size + 1, 0.f);
  p.normalizer.mean.assign(observation_size, 0.0);
  p.normalizer.var.assign(observation_size, 0.01);
  return p;
}

// What a cluster's recording shows: rod commands per agent and role, how far each rod moved,
// and the simulator's resets.
struct RecordingSummary {
  std::map<std::string, std::set<int>> roles;  // agent id -> roles it commanded
  std::map<std::string, int> commands;         // agent id -> rod commands
  double lo[8], hi[8];
  int resets = 0;
  // Rod commands recorded from an agent id, 0 for none (the recorder may have matched its
  // writer late, or never: the test then fails with the cluster's output, not a map::at throw).
  int commands_of(const std::string& id) const {
    const auto it = commands.find(id);
    return it == commands.end() ? 0 : it->second;
  }
  std::set<int> roles_of(const std::string& id) const {
    const auto it = roles.find(id);
    return it == roles.end() ? std::set<int>() : it->second;
  }
  explicit RecordingSummary(const std::string& path) {
    std::fill(lo, lo + 8, 1e9), std::fill(hi, hi + 8, -1e9);
    recording::RecordingReader reader(path);
    for (recording::Sample s; reader.next(s);) {
      const auto p = recording::decode(s);
      if (!p) continue;
      if (const auto* c = std::get_if<msg::RodCommands>(&*p)) {
        ++commands[c->agent_id()];
        for (const auto& r : c->rods()) roles[c->agent_id()].insert(r.role());
      }
      if (const auto* t = std::get_if<msg::TableState>(&*p)) {
        for (int r = 0; r < 8; ++r) {
          lo[r] = std::min(lo[r], t->rods()[r].lateral().position());
          hi[r] = std::max(hi[r], t->rods()[r].lateral().position());
        }
        for (const auto& e : t->events())
          resets += e.type() == static_cast<uint8_t>(sim2d::EventType::Reset);
      }
    }
  }
};

// deploy/clusters/agent-tick-tack.yaml as `foos up` runs it: the recording holds the agent's
// commands and the rod they moved. 4 s of table time, 200 decisions. The agent registers (and
// the table starts) only once the recorder reads its commands (--wait-command-readers 2):
// without that the recorder's reader of the volatile rod_command topic matched the writer a
// second or more of table time late (34 of 100 recorded once in 2 s; one dribble run in a full
// suite failed its 50).
TEST_F(Agent, ClusterFileRunsThePolicy) {
  ChildProcess cluster(
      {bin("foos"), "up", std::string(FOOS_SOURCE_DIR) + "/deploy/clusters/agent-tick-tack.yaml",
       "--set", "OUT=" + dir_, "--set", "TABLE_ID=t", "--set", "POLICY=" + policy_, "--set",
       "DURATION_S=4", "--set", "EPISODE_S=1"},
      log("up"));
  ASSERT_EQ(cluster.wait(90s), 0) << cluster.output();
  const RecordingSummary r(dir_ + "/agent-tick-tack-t.rec");
  EXPECT_GE(r.commands_of("foos-agent.home"), 190) << cluster.output();
  EXPECT_GT(r.hi[2] - r.lo[2], 0.01) << cluster.output();
}

// deploy/clusters/agent-dribble.yaml: the agent's midfield, episodes of the last lesson.
TEST_F(Agent, DribbleClusterFileRunsThePolicy) {
  const std::string policy = dir_ + "/dribble.pb";
  learning::save_policy(policy, random_task_policy("dribble", 16, 1));
  ChildProcess cluster(
      {bin("foos"), "up", std::string(FOOS_SOURCE_DIR) + "/deploy/clusters/agent-dribble.yaml",
       "--set", "OUT=" + dir_, "--set", "TABLE_ID=t", "--set", "POLICY=" + policy, "--set",
       "DURATION_S=4", "--set", "EPISODE_S=1"},
      log("up-dribble"));
  ASSERT_EQ(cluster.wait(90s), 0) << cluster.output();
  const RecordingSummary r(dir_ + "/agent-dribble-t.rec");
  EXPECT_GE(r.commands_of("foos-agent.home"), 190) << cluster.output();
  EXPECT_EQ(r.roles_of("foos-agent.home"), std::set<int>({2})) << cluster.output();
  EXPECT_GT(r.hi[2] - r.lo[2], 0.01) << cluster.output();
  EXPECT_GE(r.resets, 2) << cluster.output();  // the first episode and at least one more
}

// deploy/clusters/agent-forward-pass.yaml: two players, each through its side's control: the
// agent passes with its midfield and receives with its attack, foos-opponent's paper policy
// drives the away midfield. 8 s of table time (about 3 s of wall time in lockstep), 400
// decisions: both register only once the recorder reads their commands (--wait-command-readers
// 2; without, it once recorded none of the opponent's commands in 4 s on a loaded machine).
TEST_F(Agent, ForwardPassClusterFilePlaysTheAgentAgainstTheOpponentService) {
  const std::string policy = dir_ + "/forward_pass.pb";
  learning::save_policy(policy, random_task_policy("forward_pass", 24, 2));
  ChildProcess cluster(
      {bin("foos"), "up", std::string(FOOS_SOURCE_DIR) + "/deploy/clusters/agent-forward-pass.yaml",
       "--set", "OUT=" + dir_, "--set", "TABLE_ID=t", "--set", "POLICY=" + policy, "--set",
       "DURATION_S=8", "--set", "OPPONENT=oscillating"},
      log("up-forward-pass"));
  ASSERT_EQ(cluster.wait(90s), 0) << cluster.output();
  const RecordingSummary r(dir_ + "/agent-forward-pass-t.rec");
  EXPECT_GE(r.commands_of("foos-agent.home"), 380) << cluster.output();
  EXPECT_EQ(r.roles_of("foos-agent.home"), std::set<int>({2, 3})) << cluster.output();
  EXPECT_GE(r.commands_of("foos-opponent.away"), 380) << cluster.output();
  // Its midfield plays, its other rods are held raised.
  EXPECT_EQ(r.roles_of("foos-opponent.away"), std::set<int>({0, 1, 2, 3})) << cluster.output();
  // The oscillating opponent sweeps its midfield; the agent's rods move.
  EXPECT_GT(r.hi[6] - r.lo[6], 0.03) << cluster.output();
  EXPECT_GT(r.hi[2] - r.lo[2] + r.hi[3] - r.lo[3], 0.01) << cluster.output();
  EXPECT_GE(r.resets, 1) << cluster.output();
}

TEST_F(Agent, EvalReportsReturnsAndMetricsDeterministically) {
  std::string out;
  ASSERT_EQ(run("eval " + policy_ + " --episodes 6 --seed 3 --csv " + dir_ + "/a.csv", &out), 0)
      << out;
  EXPECT_NE(out.find("return: mean"), std::string::npos) << out;
  EXPECT_NE(out.find("tick_tacks: mean"), std::string::npos) << out;
  const auto a = read_csv(dir_ + "/a.csv");
  ASSERT_EQ(a.size(), 7u);
  EXPECT_EQ(a[0], std::vector<std::string>({"episode", "seed", "return", "length", "tick_tacks"}));
  EXPECT_EQ(a[1][1], "3");
  // The same episodes on two threads.
  out.clear();
  ASSERT_EQ(
      run("eval " + policy_ + " --episodes 6 --seed 3 --threads 2 --csv " + dir_ + "/b.csv", &out),
      0)
      << out;
  EXPECT_EQ(read_csv(dir_ + "/b.csv"), a);
  // Stochastic actions: reproducible for a seed.
  out.clear();
  ASSERT_EQ(run("eval " + policy_ + " --episodes 3 --stochastic --csv " + dir_ + "/c.csv", &out),
            0);
  out.clear();
  ASSERT_EQ(run("eval " + policy_ + " --episodes 3 --stochastic --csv " + dir_ + "/d.csv", &out),
            0);
  EXPECT_EQ(read_csv(dir_ + "/c.csv"), read_csv(dir_ + "/d.csv"));
}

TEST_F(Agent, EvalRefusesABadPolicyFileAndAnotherTask) {
  std::string out;
  const std::string bad = dir_ + "/corrupt.pb";
  std::ofstream(bad) << "FOOSPOL1 and then nonsense";
  EXPECT_EQ(run("eval " + bad + " --episodes 1", &out), 2) << out;
  EXPECT_NE(out.find(bad), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("eval " + dir_ + "/missing.pb --episodes 1", &out), 2) << out;
  EXPECT_NE(out.find("missing.pb"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("eval " + policy_ + " --episodes 1 --task dribble", &out), 2) << out;
  EXPECT_NE(out.find("tick_tack"), std::string::npos) << out;
}

}  // namespace
}  // namespace foos
