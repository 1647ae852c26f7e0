// Time of the PPO network core on one core, printed as a table: forward and forward + backward
// of paper 001's 4 x 256 tanh MLP (30 inputs, 8 outputs) at batch 1, 64, 256 and 1024, in
// microseconds per batch and samples per second, and one Adam step over its parameters.
// usage: bench_learning [seconds per case (default 0.5)]
#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "foos/learning/distributions.h"
#include "foos/learning/mlp.h"

using namespace foos::learning;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kInputs = 30;
constexpr int kOutputs = 8;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Runs `body` repeatedly for about `seconds` after a warm-up; returns seconds per call.
template <typename F>
double time_per_call(double seconds, F body) {
  for (int i = 0; i < 3; ++i) body();
  long calls = 0;
  const Clock::time_point t0 = Clock::now();
  double elapsed = 0.0;
  do {
    for (int i = 0; i < 8; ++i) body();
    calls += 8;
    elapsed = seconds_since(t0);
  } while (elapsed < seconds);
  return elapsed / static_cast<double>(calls);
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.5;
  Eigen::setNbThreads(1);

  MlpConfig config;
  config.layer_sizes = {kInputs, 256, 256, 256, 256, kOutputs};
  config.activation = Activation::kTanh;
  config.output_gain = 0.01;
  config.seed = 1;
  Mlp<float> net(config);
  MlpGradients<float> grads(net);
  Adam<float> adam(net.parameter_count());

  std::printf("MLP %d-256-256-256-256-%d tanh, float, %ld parameters, 1 thread", kInputs, kOutputs,
              static_cast<long>(net.parameter_count()));
#if defined(__AVX512F__)
  std::printf(", AVX-512");
#elif defined(__AVX2__)
  std::printf(", AVX2");
#else
  std::printf(", SSE2 only (no -march)");
#endif
#if defined(__FMA__)
  std::printf(" + FMA");
#endif
  std::printf("\n\n");
  std::printf("%6s  %12s  %14s  %18s  %18s\n", "batch", "forward us", "fwd+bwd us",
              "forward samples/s", "fwd+bwd samples/s");

  std::mt19937_64 rng(2);
  for (const int batch : {1, 64, 256, 1024}) {
    Eigen::MatrixXf input(kInputs, batch);
    for (Eigen::Index i = 0; i < input.size(); ++i) {
      input(i) = static_cast<float>(standard_normal(rng));
    }
    const Eigen::MatrixXf d_output = Eigen::MatrixXf::Constant(kOutputs, batch, 1e-3f);
    MlpWorkspace<float> ws;
    float sink = 0.0f;  // keeps the forward pass from being optimised away
    const double forward = time_per_call(seconds, [&] { sink += net.forward(input, ws)(0, 0); });
    const double both = time_per_call(seconds, [&] {
      net.forward(input, ws);
      net.backward(d_output, ws, grads);
    });
    std::printf("%6d  %12.1f  %14.1f  %18.0f  %18.0f%s\n", batch, forward * 1e6, both * 1e6,
                batch / forward, batch / both, sink == 12345.0f ? " " : "");
  }

  const double adam_step = time_per_call(seconds, [&] { adam.step(net, grads); });
  std::printf("\nAdam step over all parameters: %.1f us\n", adam_step * 1e6);
  return 0;
}
