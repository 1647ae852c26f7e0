// Plays classic players against each other on the default table and prints a table of goals:
// one match per seed, each preset once as home and once as away, so a side advantage shows.
// usage: players_eval [--seeds N] [--seconds S] [--first-to G] [--a strong] [--b weak]
//                     [--threads T] [--control-steps K]
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "foos/control/players_classic.h"
#include "foos/control/players_match.h"

using namespace foos::control;

namespace {

struct Options {
  int seeds = 20;
  double seconds = 60.0;
  int first_to = 0;  // 0: play the whole time
  std::string a = "strong", b = "weak";
  int threads = 0;
  int control_steps = 1;  // 10: foos-control's rate over DDS
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "players_eval: %s\nusage: players_eval [--seeds N] [--seconds S] [--first-to G] "
               "[--a strong|weak] [--b strong|weak] [--threads T] [--control-steps K]\n",
               why);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage(("missing value after " + arg).c_str());
    const char* v = argv[++i];
    if (arg == "--seeds")
      o.seeds = std::atoi(v);
    else if (arg == "--seconds")
      o.seconds = std::atof(v);
    else if (arg == "--first-to")
      o.first_to = std::atoi(v);
    else if (arg == "--a")
      o.a = v;
    else if (arg == "--b")
      o.b = v;
    else if (arg == "--threads")
      o.threads = std::atoi(v);
    else if (arg == "--control-steps")
      o.control_steps = std::atoi(v);
    else
      usage(("unknown option " + arg).c_str());
  }
  if (o.seeds < 1 || o.seconds <= 0 || o.first_to < 0 || o.control_steps < 1) usage("bad value");
  return o;
}

struct Game {
  int seed;
  bool a_home;
  MatchStats stats;
  // Goals, shots and touches of preset a and b.
  int goals_a() const { return stats.score[a_home ? 0 : 1]; }
  int goals_b() const { return stats.score[a_home ? 1 : 0]; }
  int shots_a() const { return stats.shots[a_home ? 0 : 1]; }
  int shots_b() const { return stats.shots[a_home ? 1 : 0]; }
};

Game play(const Options& o, int seed, bool a_home) {
  MatchSetup setup;
  setup.table_seed = static_cast<uint64_t>(seed);
  setup.player_seed = static_cast<uint64_t>(seed);
  setup.rules->seed = static_cast<uint64_t>(seed);
  setup.rules->first_to = o.first_to;
  setup.rules->time_limit_s = o.seconds;
  setup.control_steps = o.control_steps;
  const foos::sim2d::TableModel model = foos::sim2d::build_model(setup.table, setup.table_seed);
  ClassicPlayer a(player_geometry(model, a_home ? 0 : 1), classic_skill(o.a));
  ClassicPlayer b(player_geometry(model, a_home ? 1 : 0), classic_skill(o.b));
  Game g{seed, a_home, {}};
  g.stats = a_home ? play_match(a, b, setup) : play_match(b, a, setup);
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    classic_skill(o.a), classic_skill(o.b);
  } catch (const std::exception& e) {
    usage(e.what());
  }
  std::vector<Game> games(2 * o.seeds);
  std::atomic<int> next{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (int i; (i = next++) < static_cast<int>(games.size());)
      games[i] = play(o, i / 2, i % 2 == 0);
  };
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf("a = classic_%s, b = classic_%s, %d seeds x 2 sides, %.0f s per match%s\n",
              o.a.c_str(), o.b.c_str(), o.seeds, o.seconds,
              o.first_to > 0 ? (", first to " + std::to_string(o.first_to)).c_str() : "");
  std::printf("%4s  %-4s  %7s  %7s  %7s  %7s  %6s  %6s  %8s\n", "seed", "a is", "goals a",
              "goals b", "shots a", "shots b", "serves", "stuck", "played_s");
  int ga = 0, gb = 0, sa = 0, sb = 0, wins_a = 0, wins_b = 0, scoreless = 0;
  uint64_t refused = 0;
  double played_s = 0;
  for (const Game& g : games) {
    std::printf("%4d  %-4s  %7d  %7d  %7d  %7d  %6d  %6d  %8.1f\n", g.seed,
                g.a_home ? "home" : "away", g.goals_a(), g.goals_b(), g.shots_a(), g.shots_b(),
                g.stats.serves, g.stats.stuck_reserves, g.stats.duration_s);
    ga += g.goals_a(), gb += g.goals_b(), sa += g.shots_a(), sb += g.shots_b();
    wins_a += g.goals_a() > g.goals_b();
    wins_b += g.goals_b() > g.goals_a();
    scoreless += g.goals_a() + g.goals_b() == 0;
    refused += g.stats.refused_commands;
    played_s += g.stats.duration_s;
  }
  std::printf("total: goals a %d, goals b %d (%.2f : %.2f per minute), shots a %d, shots b %d\n",
              ga, gb, 60.0 * ga / played_s, 60.0 * gb / played_s, sa, sb);
  std::printf("matches: a won %d, b won %d, drawn %d (scoreless %d) of %zu\n", wins_a, wins_b,
              static_cast<int>(games.size()) - wins_a - wins_b, scoreless, games.size());
  std::printf("refused commands: %llu; %.1f s of table time in %.1f s wall (%d threads)\n",
              static_cast<unsigned long long>(refused), played_s, wall_s, threads);
  return 0;
}
