// Training throughput of PPO on the tick-tack task, as the issue asks: decision steps per
// second end to end on this machine, split into simulation, inference and update time, for a
// 4 x 256 network (or the given one). Prints a table and the mean episode return reached.
// usage: bench_ppo [seconds (default 20)] [tables (default 64)] [hidden units (256)] [layers (4)]
#include <cstdio>
#include <cstdlib>

#include "foos/learning/ppo.h"

using namespace foos;
using namespace foos::learning;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 20.0;
  const int tables = argc > 2 ? std::atoi(argv[2]) : 64;
  Hyperparameters hp;
  hp.hidden_units = argc > 3 ? std::atoi(argv[3]) : 256;
  hp.num_layers = argc > 4 ? std::atoi(argv[4]) : 4;
  if (!(seconds > 0) || tables < 1 || hp.hidden_units < 1 || hp.num_layers < 1)
    return std::fprintf(stderr, "usage: bench_ppo [seconds] [tables] [hidden] [layers]\n"), 2;
  hp.num_envs = tables;
  hp.time_horizon = 64;
  hp.buffer_size = tables * 64;
  hp.batch_size = std::min(1024, hp.buffer_size);
  hp.num_epoch = 3;
  hp.normalize = true;
  hp.max_steps = 15000000;
  const sim2d::TableModel model = sim2d::build_model(sim2d::TableConfig::defaults());
  TaskBatch batch(
      tables, [&](int) { return std::make_unique<TickTackTask>(model, TickTackTask::Config{}); }, 1,
      0);
  Ppo ppo(hp, batch);
  const auto t0 = std::chrono::steady_clock::now();
  double wall = 0;
  while (wall < seconds) {
    ppo.iterate();
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const PpoStats& s = ppo.stats();
  std::printf("tick-tack PPO, %d tables, %dx%d tanh, buffer %d, batch %d, %d epochs\n", tables,
              hp.num_layers, hp.hidden_units, hp.buffer_size, hp.batch_size, hp.num_epoch);
  std::printf("%-40s %12s %10s\n", "part", "seconds", "share");
  const double total = s.sim_s + s.inference_s + s.update_s;
  std::printf("%-40s %12.2f %9.1f%%\n", "simulation (TaskBatch::step)", s.sim_s,
              100 * s.sim_s / total);
  std::printf("%-40s %12.2f %9.1f%%\n", "inference (policy, value, sampling)", s.inference_s,
              100 * s.inference_s / total);
  std::printf("%-40s %12.2f %9.1f%%\n", "update (epochs of minibatches)", s.update_s,
              100 * s.update_s / total);
  std::printf("%-40s %12lld\n", "decision steps", static_cast<long long>(s.steps));
  std::printf("%-40s %12.0f\n", "decision steps/s end to end", s.steps / wall);
  std::printf("%-40s %12.0f\n", "  simulation alone, steps/s", s.steps / s.sim_s);
  std::printf("%-40s %12.3f\n", "mean episode return (last 100)", s.mean_return);
  std::printf("%-40s %12.1f\n", "mean episode length", s.mean_length);
  return 0;
}
