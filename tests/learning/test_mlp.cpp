// The MLP, Adam and the action distributions: gradients against central finite differences,
// optimisation to stated errors, exact parameter and optimizer-state round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "foos/learning/distributions.h"
#include "foos/learning/mlp.h"

using namespace foos::learning;

namespace {

using MatrixD = Eigen::MatrixXd;
using VectorD = Eigen::VectorXd;
using RowVectorD = Eigen::RowVectorXd;

MatrixD random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng,
                      double scale = 1.0) {
  MatrixD m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = scale * standard_normal(rng);
  }
  return m;
}

// Largest |analytic - numeric| / max(1, |numeric|) over all parameters of loss = sum(w .* out).
double worst_parameter_gradient_error(Activation activation) {
  MlpConfig config;
  config.layer_sizes = {4, 7, 5, 3};
  config.activation = activation;
  config.output_gain = 1.0;
  config.seed = 11;
  Mlp<double> net(config);
  std::mt19937_64 rng(3);
  // Non-zero biases so relu units are not all on the same side at init.
  for (int l = 0; l < net.num_layers(); ++l)
    net.bias(l) = random_matrix(net.bias(l).size(), 1, rng, 0.3);
  const MatrixD input = random_matrix(4, 6, rng);
  const MatrixD w = random_matrix(3, 6, rng);

  MlpWorkspace<double> ws;
  MlpGradients<double> grads(net);
  net.forward(input, ws);
  net.backward(w, ws, grads);

  auto loss = [&] { return (net.forward(input, ws).array() * w.array()).sum(); };
  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < net.parameter_count(); ++i) {
    const double saved = net.parameters()(i);
    net.mutable_parameters()(i) = saved + h;
    const double up = loss();
    net.mutable_parameters()(i) = saved - h;
    const double down = loss();
    net.mutable_parameters()(i) = saved;
    const double numeric = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(grads.flat()(i) - numeric) / std::max(1.0, std::abs(numeric)));
  }
  return worst;
}

}  // namespace

TEST(MlpGradient, TanhMatchesFiniteDifferences) {
  EXPECT_LT(worst_parameter_gradient_error(Activation::kTanh), 1e-7);
}

TEST(MlpGradient, ReluMatchesFiniteDifferences) {
  EXPECT_LT(worst_parameter_gradient_error(Activation::kRelu), 1e-7);
}

TEST(MlpGradient, FloatAgreesWithDouble) {
  MlpConfig config;
  config.layer_sizes = {6, 16, 16, 4};
  config.seed = 5;
  Mlp<double> net_d(config);
  Mlp<float> net_f(config);
  std::mt19937_64 rng(8);
  const MatrixD input = random_matrix(6, 10, rng);
  const MatrixD w = random_matrix(4, 10, rng);
  MlpWorkspace<double> ws_d;
  MlpWorkspace<float> ws_f;
  MlpGradients<double> g_d(net_d);
  MlpGradients<float> g_f(net_f);
  const MatrixD out_d = net_d.forward(input, ws_d);
  const Eigen::MatrixXf out_f = net_f.forward(input.cast<float>(), ws_f);
  net_d.backward(w, ws_d, g_d);
  net_f.backward(w.cast<float>(), ws_f, g_f);
  EXPECT_LT((out_f.cast<double>() - out_d).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((g_f.flat().cast<double>() - g_d.flat()).norm() / g_d.flat().norm(), 1e-5);
}

TEST(MlpGradient, PolicyLossThroughCategoricalMatchesFiniteDifferences) {
  // The path PPO takes: logits = net(obs), loss = sum_b c_b log p(a_b) - beta * H.
  MlpConfig config;
  config.layer_sizes = {5, 8, 6};
  config.seed = 2;
  Mlp<double> net(config);
  const auto dist = MultiCategorical<double>::ternary(2);
  std::mt19937_64 rng(21);
  const MatrixD obs = random_matrix(5, 4, rng);
  Eigen::MatrixXi actions(2, 4);
  actions << 0, 1, 2, 1, 2, 2, 0, 1;
  RowVectorD c(4);
  c << 0.5, -1.0, 2.0, 0.25;
  const double beta = 0.3;

  MlpWorkspace<double> ws;
  auto loss = [&] {
    const MatrixD logits = net.forward(obs, ws);
    RowVectorD lp(4), h(4);
    dist.log_prob(logits, actions, lp);
    dist.entropy(logits, h);
    return (c.array() * lp.array()).sum() - beta * h.sum();
  };
  const MatrixD logits = net.forward(obs, ws);
  MatrixD d_logits = MatrixD::Zero(6, 4);
  dist.add_log_prob_gradient(logits, actions, c, d_logits);
  dist.add_entropy_gradient(logits, RowVectorD::Constant(4, -beta), d_logits);
  MlpGradients<double> grads(net);
  net.backward(d_logits, ws, grads);

  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < net.parameter_count(); ++i) {
    const double saved = net.parameters()(i);
    net.mutable_parameters()(i) = saved + h;
    const double up = loss();
    net.mutable_parameters()(i) = saved - h;
    const double down = loss();
    net.mutable_parameters()(i) = saved;
    const double numeric = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(grads.flat()(i) - numeric) / std::max(1.0, std::abs(numeric)));
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(Mlp, BatchedForwardEqualsPerSampleForwardAcrossBatchSizes) {
  MlpConfig config;
  config.layer_sizes = {3, 9, 2};
  config.activation = Activation::kRelu;
  config.seed = 4;
  Mlp<float> net(config);
  std::mt19937_64 rng(6);
  const Eigen::MatrixXf input = random_matrix(3, 7, rng).cast<float>();
  MlpWorkspace<float> ws;
  // A big batch first, then smaller ones reuse its buffers.
  const Eigen::MatrixXf batched = net.forward(input, ws);
  for (Eigen::Index b = 0; b < input.cols(); ++b) {
    const Eigen::MatrixXf single = net.forward(input.col(b), ws);
    EXPECT_LT((single - batched.col(b)).cwiseAbs().maxCoeff(), 1e-6f) << "sample " << b;
  }
}

TEST(Mlp, GradientsOfTwoHalfBatchesAddUpToTheFullBatch) {
  MlpConfig config;
  config.layer_sizes = {3, 8, 8, 2};
  config.seed = 9;
  Mlp<double> net(config);
  std::mt19937_64 rng(10);
  const MatrixD input = random_matrix(3, 8, rng);
  const MatrixD d_out = random_matrix(2, 8, rng);
  MlpWorkspace<double> ws;
  MlpGradients<double> full(net), halves(net);
  net.forward(input, ws);
  net.backward(d_out, ws, full);
  net.forward(input.leftCols(4), ws);
  net.backward(d_out.leftCols(4), ws, halves);
  net.forward(input.rightCols(4), ws);
  net.backward(d_out.rightCols(4), ws, halves);
  EXPECT_LT((full.flat() - halves.flat()).cwiseAbs().maxCoeff(), 1e-12);
  halves.set_zero();
  EXPECT_EQ(halves.norm(), 0.0);
}

TEST(Mlp, OrthogonalInitIsOrthonormalTimesGain) {
  MlpConfig config;
  config.layer_sizes = {30, 64, 64, 8};
  config.output_gain = 0.01;
  config.seed = 1;
  Mlp<double> net(config);
  // 64 x 30: orthonormal columns times sqrt(2); 8 x 64: orthonormal rows times 0.01.
  const MatrixD w0 = net.weight(0);
  EXPECT_LT((w0.transpose() * w0 - 2.0 * MatrixD::Identity(30, 30)).cwiseAbs().maxCoeff(), 1e-12);
  const MatrixD w2 = net.weight(2);
  EXPECT_LT((w2 * w2.transpose() - 1e-4 * MatrixD::Identity(8, 8)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(net.bias(1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(net.parameter_count(), 64 * 30 + 64 + 64 * 64 + 64 + 8 * 64 + 8);
}

TEST(Mlp, ScaledUniformInitStaysWithinItsBound) {
  MlpConfig config;
  config.layer_sizes = {16, 32, 4};
  config.init = Init::kScaledUniform;
  config.hidden_gain = 1.0;
  config.seed = 3;
  Mlp<float> net(config);
  EXPECT_LE(net.weight(0).cwiseAbs().maxCoeff(), 0.25f);  // 1 / sqrt(16)
  EXPECT_GT(net.weight(0).cwiseAbs().maxCoeff(), 0.2f);   // and fills it
}

TEST(Mlp, SeedDeterminesParameters) {
  MlpConfig config;
  config.layer_sizes = {5, 12, 3};
  config.seed = 77;
  const Mlp<float> a(config), b(config);
  config.seed = 78;
  const Mlp<float> c(config);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
}

TEST(Mlp, ParameterRoundTripIsExact) {
  MlpConfig config;
  config.layer_sizes = {5, 12, 12, 3};
  config.seed = 1;
  const Mlp<float> source(config);
  const std::vector<float> flat(source.parameters().begin(), source.parameters().end());
  config.seed = 2;
  Mlp<float> copy(config);
  copy.set_parameters(flat);
  EXPECT_EQ(copy.parameters(), source.parameters());
  std::mt19937_64 rng(4);
  const Eigen::MatrixXf input = random_matrix(5, 3, rng).cast<float>();
  MlpWorkspace<float> ws_a, ws_b;
  EXPECT_EQ(Eigen::MatrixXf(source.forward(input, ws_a)),
            Eigen::MatrixXf(copy.forward(input, ws_b)));
  EXPECT_THROW(copy.set_parameters(std::span<const float>(flat.data(), flat.size() - 1)),
               std::invalid_argument);
}

TEST(Mlp, BadConfigIsRefusedNamingTheField) {
  MlpConfig config;
  config.layer_sizes = {4, 0, 2};
  try {
    Mlp<float> net(config);
    FAIL() << "accepted a zero-width layer";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mlp.layer_sizes[1]"), std::string::npos) << e.what();
  }
  config.layer_sizes = {4};
  EXPECT_THROW(Mlp<float>{config}, std::invalid_argument);
}

TEST(Adam, MinimisesAnIllConditionedQuadratic) {
  // f(x) = sum_i a_i (x_i - c_i)^2, curvatures over 3 decades; Adam's steps are scale-free.
  const VectorD a = (VectorD(4) << 1000.0, 10.0, 1.0, 0.5).finished();
  const VectorD c = (VectorD(4) << 1.0, -2.0, 0.5, 3.0).finished();
  VectorD x = VectorD::Zero(4);
  VectorD g(4);
  AdamConfig config;
  config.learning_rate = 0.05;
  Adam<double> adam(4, config);
  for (int step = 0; step < 2000; ++step) {
    g = 2.0 * a.cwiseProduct(x - c);
    const ParameterBlock<double> block{x.data(), g.data(), 4};
    adam.step(std::span<const ParameterBlock<double>>(&block, 1));
  }
  EXPECT_LT((x - c).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(adam.step_count(), 2000);
}

TEST(Adam, FitsSineWithATanhNetwork) {
  MlpConfig config;
  config.layer_sizes = {1, 32, 32, 1};
  config.seed = 7;
  Mlp<float> net(config);
  AdamConfig adam_config;
  adam_config.learning_rate = 3e-3;
  Adam<float> adam(net.parameter_count(), adam_config);
  const int n = 64;
  Eigen::MatrixXf x(1, n), y(1, n);
  for (int i = 0; i < n; ++i) {
    x(0, i) = static_cast<float>(-std::numbers::pi + 2 * std::numbers::pi * i / (n - 1));
    y(0, i) = std::sin(x(0, i));
  }
  MlpWorkspace<float> ws;
  MlpGradients<float> grads(net);
  Eigen::MatrixXf d_out(1, n);
  auto mse = [&] { return (net.forward(x, ws) - y).squaredNorm() / n; };
  const float initial = mse();
  for (int step = 0; step < 1500; ++step) {
    d_out = (2.0f / n) * (net.forward(x, ws) - y);
    grads.set_zero();
    net.backward(d_out, ws, grads);
    adam.step(net, grads);
  }
  const float final_mse = mse();
  EXPECT_GT(initial, 0.1f);
  EXPECT_LT(final_mse, 1e-3f) << "initial " << initial;
}

TEST(Adam, ClippingScalesTheGradientToMaxNorm) {
  AdamConfig config;
  config.max_grad_norm = 0.5;
  VectorD x1 = VectorD::Zero(3), x2 = VectorD::Zero(2);
  const VectorD g1 = (VectorD(3) << 3.0, 0.0, 4.0).finished();
  const VectorD g2 = (VectorD(2) << 0.0, 12.0).finished();  // global norm 13
  Adam<double> adam(5, config);
  const ParameterBlock<double> blocks[] = {{x1.data(), g1.data(), 3}, {x2.data(), g2.data(), 2}};
  const double norm = adam.step(blocks);
  EXPECT_NEAR(norm, 13.0, 1e-12);
  // The first moment after one step is (1 - beta1) times the clipped gradient.
  EXPECT_NEAR(adam.first_moment().norm() / (1 - config.beta1), 0.5, 1e-6);
  EXPECT_NEAR(adam.first_moment()(4) / adam.first_moment()(0), 4.0, 1e-12);  // direction kept

  // Below the cap nothing is scaled.
  Adam<double> unclipped(5, config);
  const VectorD small1 = g1 / 100.0, small2 = g2 / 100.0;
  const ParameterBlock<double> small[] = {{x1.data(), small1.data(), 3},
                                          {x2.data(), small2.data(), 2}};
  unclipped.step(small);
  EXPECT_NEAR(unclipped.first_moment().norm() / (1 - config.beta1), 0.13, 1e-12);
}

TEST(Adam, FirstStepMovesEachParameterByTheLearningRate) {
  AdamConfig config;
  config.learning_rate = 0.01;
  VectorD x = (VectorD(3) << 1.0, 2.0, 3.0).finished();
  const VectorD g = (VectorD(3) << 0.5, -20.0, 1e-3).finished();
  Adam<double> adam(3, config);
  const ParameterBlock<double> block{x.data(), g.data(), 3};
  adam.step(std::span<const ParameterBlock<double>>(&block, 1));
  // m_hat / sqrt(v_hat) = sign(g) on the first step (eps aside).
  EXPECT_NEAR(x(0), 0.99, 1e-8);
  EXPECT_NEAR(x(1), 2.01, 1e-8);
  EXPECT_NEAR(x(2), 2.99, 1e-7);
}

TEST(Adam, RestoredStateContinuesBitForBit) {
  MlpConfig config;
  config.layer_sizes = {2, 8, 1};
  config.seed = 3;
  Mlp<float> net(config);
  Adam<float> adam(net.parameter_count());
  MlpWorkspace<float> ws;
  MlpGradients<float> grads(net);
  std::mt19937_64 rng(1);
  const Eigen::MatrixXf x = random_matrix(2, 16, rng).cast<float>();
  auto train_step = [&](Mlp<float>& n, Adam<float>& a) {
    const Eigen::MatrixXf d_out = n.forward(x, ws) - Eigen::MatrixXf::Ones(1, 16);
    grads.set_zero();
    n.backward(d_out, ws, grads);
    a.step(n, grads);
  };
  for (int i = 0; i < 5; ++i) train_step(net, adam);

  // What a checkpoint holds: flat parameters, both moments, the step count.
  const std::vector<float> params(net.parameters().begin(), net.parameters().end());
  const std::vector<float> m(adam.first_moment().begin(), adam.first_moment().end());
  const std::vector<float> v(adam.second_moment().begin(), adam.second_moment().end());
  Mlp<float> resumed(config);
  resumed.set_parameters(params);
  Adam<float> resumed_adam(resumed.parameter_count());
  resumed_adam.restore(m, v, adam.step_count());

  for (int i = 0; i < 5; ++i) {
    train_step(net, adam);
    train_step(resumed, resumed_adam);
  }
  EXPECT_EQ(net.parameters(), resumed.parameters());
  EXPECT_EQ(adam.second_moment(), resumed_adam.second_moment());
  EXPECT_THROW(resumed_adam.restore(std::span<const float>(m.data(), 3), v, 1),
               std::invalid_argument);
}

// Central differences of a scalar function of a matrix, compared to an analytic gradient.
template <typename F>
double worst_matrix_gradient_error(MatrixD at, const MatrixD& analytic, F f) {
  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < at.size(); ++i) {
    const double saved = at(i);
    at(i) = saved + h;
    const double up = f(at);
    at(i) = saved - h;
    const double down = f(at);
    at(i) = saved;
    const double numeric = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(analytic(i) - numeric) / std::max(1.0, std::abs(numeric)));
  }
  return worst;
}

TEST(DistributionCategorical, LogProbGradientMatchesFiniteDifferences) {
  const MultiCategorical<double> dist({3, 3, 2});
  std::mt19937_64 rng(12);
  const MatrixD logits = random_matrix(8, 5, rng, 2.0);
  Eigen::MatrixXi actions(3, 5);
  actions << 0, 1, 2, 2, 1, 2, 0, 1, 1, 0, 1, 1, 0, 0, 1;
  const RowVectorD w = random_matrix(1, 5, rng);
  MatrixD analytic = MatrixD::Zero(8, 5);
  dist.add_log_prob_gradient(logits, actions, w, analytic);
  const double err = worst_matrix_gradient_error(logits, analytic, [&](const MatrixD& z) {
    RowVectorD lp(5);
    dist.log_prob(z, actions, lp);
    return (w.array() * lp.array()).sum();
  });
  EXPECT_LT(err, 1e-8);
}

TEST(DistributionCategorical, EntropyGradientMatchesFiniteDifferences) {
  const auto dist = MultiCategorical<double>::ternary(4);
  std::mt19937_64 rng(13);
  const MatrixD logits = random_matrix(12, 6, rng, 2.0);
  const RowVectorD w = random_matrix(1, 6, rng);
  MatrixD analytic = MatrixD::Zero(12, 6);
  dist.add_entropy_gradient(logits, w, analytic);
  const double err = worst_matrix_gradient_error(logits, analytic, [&](const MatrixD& z) {
    RowVectorD h(6);
    dist.entropy(z, h);
    return (w.array() * h.array()).sum();
  });
  EXPECT_LT(err, 1e-8);
}

TEST(DistributionCategorical, UniformLogitsGiveLogThreePerBranch) {
  const auto dist = MultiCategorical<float>::ternary(2);
  const Eigen::MatrixXf logits = Eigen::MatrixXf::Constant(6, 2, 5.0f);
  Eigen::RowVectorXf h(2), lp(2);
  dist.entropy(logits, h);
  Eigen::MatrixXi actions = Eigen::MatrixXi::Zero(2, 2);
  dist.log_prob(logits, actions, lp);
  EXPECT_NEAR(h(0), 2 * std::log(3.0), 1e-6);
  EXPECT_NEAR(lp(1), -2 * std::log(3.0), 1e-6);
}

TEST(DistributionCategorical, LargeLogitsStayFinite) {
  const auto dist = MultiCategorical<float>::ternary(1);
  Eigen::MatrixXf logits(3, 1);
  logits << 1000.0f, 0.0f, -1000.0f;
  Eigen::MatrixXi actions(1, 1);
  actions << 2;
  Eigen::RowVectorXf lp(1), h(1);
  dist.log_prob(logits, actions, lp);
  dist.entropy(logits, h);
  EXPECT_NEAR(lp(0), -2000.0f, 1e-3f);
  EXPECT_NEAR(h(0), 0.0f, 1e-6f);
}

TEST(DistributionCategorical, SampleFrequenciesFollowTheSoftmax) {
  const auto dist = MultiCategorical<double>::ternary(2);
  MatrixD logits(6, 1);
  logits << 0.0, 1.0, -1.0, 2.0, 2.0, 0.0;
  const int n = 40000;
  const MatrixD batch = logits.replicate(1, n);
  Eigen::MatrixXi actions(2, n);
  std::mt19937_64 rng(99);
  dist.sample(batch, rng, actions);
  for (int k = 0; k < 2; ++k) {
    const Eigen::ArrayXd p = logits.col(0).segment(3 * k, 3).array().exp() /
                             logits.col(0).segment(3 * k, 3).array().exp().sum();
    for (int i = 0; i < 3; ++i) {
      const double freq = (actions.row(k).array() == i).cast<double>().sum() / n;
      const double sigma = std::sqrt(p(i) * (1 - p(i)) / n);
      EXPECT_NEAR(freq, p(i), 4 * sigma) << "branch " << k << " action " << i;
    }
  }
  Eigen::MatrixXi best(2, 1);
  dist.mode(logits, best);
  EXPECT_EQ(best(0, 0), 1);
  EXPECT_EQ(best(1, 0), 0);  // a tie goes to the first
}

TEST(DistributionCategorical, SameSeedSameSamples) {
  const auto dist = MultiCategorical<float>::ternary(2);
  const Eigen::MatrixXf logits = Eigen::MatrixXf::Zero(6, 50);
  Eigen::MatrixXi a(2, 50), b(2, 50);
  std::mt19937_64 r1(5), r2(5);
  dist.sample(logits, r1, a);
  dist.sample(logits, r2, b);
  EXPECT_EQ(a, b);
}

TEST(DistributionGaussian, LogProbMatchesTheUnivariateDensity) {
  const DiagonalGaussian<double> dist(2);
  MatrixD mean(2, 1), x(2, 1);
  mean << 0.5, -1.0;
  x << 1.0, 0.0;
  const VectorD log_std = (VectorD(2) << std::log(0.5), std::log(2.0)).finished();
  RowVectorD lp(1);
  dist.log_prob(mean, log_std, x, lp);
  auto log_normal = [](double v, double mu, double s) {
    return -0.5 * std::pow((v - mu) / s, 2) - std::log(s * std::sqrt(2 * std::numbers::pi));
  };
  EXPECT_NEAR(lp(0), log_normal(1.0, 0.5, 0.5) + log_normal(0.0, -1.0, 2.0), 1e-12);
  EXPECT_NEAR(dist.entropy(log_std), std::log(0.5 * 2.0) + (1 + std::log(2 * std::numbers::pi)),
              1e-12);
}

TEST(DistributionGaussian, LogProbGradientMatchesFiniteDifferences) {
  const DiagonalGaussian<double> dist(3);
  std::mt19937_64 rng(14);
  const MatrixD mean = random_matrix(3, 5, rng);
  const MatrixD x = random_matrix(3, 5, rng, 1.5);
  const VectorD log_std = random_matrix(3, 1, rng, 0.5);
  const RowVectorD w = random_matrix(1, 5, rng);
  MatrixD d_mean = MatrixD::Zero(3, 5);
  VectorD d_log_std = VectorD::Zero(3);
  dist.add_log_prob_gradient(mean, log_std, x, w, d_mean, d_log_std);
  auto weighted = [&](const MatrixD& mu, const VectorD& ls) {
    RowVectorD lp(5);
    dist.log_prob(mu, ls, x, lp);
    return (w.array() * lp.array()).sum();
  };
  EXPECT_LT(worst_matrix_gradient_error(mean, d_mean,
                                        [&](const MatrixD& mu) { return weighted(mu, log_std); }),
            1e-8);
  EXPECT_LT(worst_matrix_gradient_error(log_std, d_log_std,
                                        [&](const MatrixD& ls) { return weighted(mean, ls); }),
            1e-8);
}

TEST(DistributionGaussian, EntropyGradientMatchesFiniteDifferences) {
  const DiagonalGaussian<double> dist(2);
  const VectorD log_std = (VectorD(2) << -0.3, 0.7).finished();
  const RowVectorD w = (RowVectorD(3) << 0.5, 1.0, -2.0).finished();
  VectorD analytic = VectorD::Zero(2);
  dist.add_entropy_gradient(w, analytic);
  EXPECT_LT(worst_matrix_gradient_error(
                log_std, analytic, [&](const MatrixD& ls) { return w.sum() * dist.entropy(ls); }),
            1e-8);
}

TEST(DistributionGaussian, SamplesHaveTheMeanAndStd) {
  const DiagonalGaussian<double> dist(2);
  const int n = 40000;
  MatrixD mean(2, n);
  mean.row(0).setConstant(0.3);
  mean.row(1).setConstant(-2.0);
  const VectorD log_std = (VectorD(2) << std::log(0.2), std::log(1.5)).finished();
  MatrixD x(2, n);
  std::mt19937_64 rng(7);
  dist.sample(mean, log_std, rng, x);
  const VectorD sample_mean = x.rowwise().mean();
  const VectorD sample_std =
      ((x.colwise() - sample_mean).array().square().rowwise().sum() / (n - 1)).sqrt();
  // Standard errors: std / sqrt(n) for the mean, std / sqrt(2n) for the std; 4 of them.
  EXPECT_NEAR(sample_mean(0), 0.3, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(sample_mean(1), -2.0, 4 * 1.5 / std::sqrt(n));
  EXPECT_NEAR(sample_std(0), 0.2, 4 * 0.2 / std::sqrt(2.0 * n));
  EXPECT_NEAR(sample_std(1), 1.5, 4 * 1.5 / std::sqrt(2.0 * n));
}
