#include "foos/learning/mlp.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "foos/learning/distributions.h"

namespace foos::learning {
namespace {

// A gain-scaled orthogonal rows x cols matrix (Saxe et al.): the Q of a Gaussian matrix's QR,
// signs fixed by R's diagonal so the result is uniform over orthogonal matrices.
Eigen::MatrixXd orthogonal(Eigen::Index rows, Eigen::Index cols, double gain,
                           std::mt19937_64& rng) {
  const Eigen::Index tall = std::max(rows, cols);
  const Eigen::Index wide = std::min(rows, cols);
  Eigen::MatrixXd a(tall, wide);
  for (Eigen::Index j = 0; j < wide; ++j) {
    for (Eigen::Index i = 0; i < tall; ++i) a(i, j) = standard_normal(rng);
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(tall, wide);
  const Eigen::MatrixXd& r = qr.matrixQR();
  for (Eigen::Index j = 0; j < wide; ++j) {
    if (r(j, j) < 0) q.col(j) *= -1.0;
  }
  if (rows < cols) q.transposeInPlace();
  return gain * q;
}

std::string config_error(const std::string& field, const std::string& what, double got) {
  return "mlp." + field + ": " + what + " (got " + std::to_string(got) + ")";
}

}  // namespace

template <typename Scalar>
MlpGradients<Scalar>::MlpGradients(const Mlp<Scalar>& net)
    : layout_(net.layout()), flat_(Vector::Zero(net.parameter_count())) {}

template <typename Scalar>
Mlp<Scalar>::Mlp(const MlpConfig& config) : config_(config) {
  const std::vector<int>& sizes = config_.layer_sizes;
  if (sizes.size() < 2) {
    throw std::invalid_argument(config_error("layer_sizes", "needs at least input and output",
                                             static_cast<double>(sizes.size())));
  }
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (sizes[i] < 1) {
      throw std::invalid_argument(
          config_error("layer_sizes[" + std::to_string(i) + "]", "must be >= 1", sizes[i]));
    }
  }
  if (!(config_.hidden_gain > 0)) {
    throw std::invalid_argument(config_error("hidden_gain", "must be > 0", config_.hidden_gain));
  }
  if (!(config_.output_gain > 0)) {
    throw std::invalid_argument(config_error("output_gain", "must be > 0", config_.output_gain));
  }

  Eigen::Index offset = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    LayerLayout layer;
    layer.rows = sizes[l + 1];
    layer.cols = sizes[l];
    layer.weight_offset = offset;
    layer.bias_offset = offset + layer.rows * layer.cols;
    offset = layer.bias_offset + layer.rows;
    layout_.push_back(layer);
  }
  parameters_ = Vector::Zero(offset);  // biases start at zero

  std::mt19937_64 rng(config_.seed);
  for (int l = 0; l < num_layers(); ++l) {
    const LayerLayout& layer = layout_[l];
    const double gain = l + 1 == num_layers() ? config_.output_gain : config_.hidden_gain;
    if (config_.init == Init::kOrthogonal) {
      weight(l) = orthogonal(layer.rows, layer.cols, gain, rng).template cast<Scalar>();
    } else {
      const double limit = gain / std::sqrt(static_cast<double>(layer.cols));
      auto w = weight(l);
      for (Eigen::Index j = 0; j < layer.cols; ++j) {
        for (Eigen::Index i = 0; i < layer.rows; ++i) {
          w(i, j) = static_cast<Scalar>(limit * (2.0 * uniform01(rng) - 1.0));
        }
      }
    }
  }
}

template <typename Scalar>
Eigen::Map<const typename Mlp<Scalar>::Matrix> Mlp<Scalar>::forward(
    const Eigen::Ref<const Matrix>& input, MlpWorkspace<Scalar>& ws) const {
  if (input.rows() != input_size()) {
    throw std::invalid_argument("Mlp::forward: input has " + std::to_string(input.rows()) +
                                " rows, the network takes " + std::to_string(input_size()));
  }
  const Eigen::Index batch = input.cols();
  const std::vector<int>& sizes = config_.layer_sizes;
  // Grow only: a smaller batch reuses the leading columns (contiguous in column-major).
  bool fits = ws.activations_.size() == sizes.size();
  for (std::size_t i = 0; fits && i < sizes.size(); ++i) {
    fits = ws.activations_[i].rows() == sizes[i] && ws.activations_[i].cols() >= batch;
  }
  if (!fits) {
    const Eigen::Index capacity =
        std::max<Eigen::Index>(batch, ws.activations_.empty() ? 0 : ws.activations_[0].cols());
    ws.activations_.resize(sizes.size());
    int widest = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      ws.activations_[i].resize(sizes[i], capacity);
      widest = std::max(widest, sizes[i]);
    }
    for (Matrix& d : ws.delta_) d.resize(widest, capacity);
  }
  ws.batch_ = batch;

  Eigen::Map<Matrix>(ws.activations_[0].data(), input.rows(), batch) = input;
  for (int l = 0; l < num_layers(); ++l) {
    const LayerLayout& layer = layout_[l];
    Eigen::Map<const Matrix> in(ws.activations_[l].data(), layer.cols, batch);
    Eigen::Map<Matrix> out(ws.activations_[l + 1].data(), layer.rows, batch);
    out.noalias() = weight(l) * in;
    out.colwise() += bias(l);
    if (l + 1 < num_layers()) {
      if (config_.activation == Activation::kTanh) {
        out.array() = out.array().tanh();
      } else {
        out.array() = out.array().max(Scalar(0));
      }
    }
  }
  return ws.output();
}

template <typename Scalar>
void Mlp<Scalar>::backward(const Eigen::Ref<const Matrix>& d_output, MlpWorkspace<Scalar>& ws,
                           MlpGradients<Scalar>& gradients) const {
  const Eigen::Index batch = ws.batch_;
  if (ws.activations_.size() != config_.layer_sizes.size() || d_output.rows() != output_size() ||
      d_output.cols() != batch) {
    throw std::invalid_argument(
        "Mlp::backward: d_output must be output size x the batch of the "
        "workspace's last forward pass");
  }
  if (gradients.flat().size() != parameter_count()) {
    throw std::invalid_argument("Mlp::backward: gradients are not this network's");
  }
  int current = 0;
  Eigen::Map<Matrix>(ws.delta_[0].data(), output_size(), batch) = d_output;
  for (int l = num_layers() - 1; l >= 0; --l) {
    const LayerLayout& layer = layout_[l];
    Eigen::Map<const Matrix> delta(ws.delta_[current].data(), layer.rows, batch);
    Eigen::Map<const Matrix> in(ws.activations_[l].data(), layer.cols, batch);
    gradients.weight(l).noalias() += delta * in.transpose();
    gradients.bias(l) += delta.rowwise().sum();
    if (l == 0) break;
    Eigen::Map<Matrix> delta_in(ws.delta_[1 - current].data(), layer.cols, batch);
    delta_in.noalias() = weight(l).transpose() * delta;
    // `in` is the previous layer's activation output: its derivative in terms of the output.
    if (config_.activation == Activation::kTanh) {
      delta_in.array() *= Scalar(1) - in.array().square();
    } else {
      delta_in.array() = (in.array() > Scalar(0)).select(delta_in.array(), Scalar(0));
    }
    current = 1 - current;
  }
}

template <typename Scalar>
void Mlp<Scalar>::set_parameters(std::span<const Scalar> values) {
  if (static_cast<Eigen::Index>(values.size()) != parameter_count()) {
    throw std::invalid_argument("Mlp::set_parameters: got " + std::to_string(values.size()) +
                                " values, the network has " + std::to_string(parameter_count()));
  }
  parameters_ = Eigen::Map<const Vector>(values.data(), parameter_count());
}

template <typename Scalar>
Scalar global_gradient_norm(std::span<const ParameterBlock<Scalar>> blocks) {
  Scalar squared = 0;
  for (const ParameterBlock<Scalar>& b : blocks) {
    squared += Eigen::Map<const VectorX<Scalar>>(b.gradients, b.size).squaredNorm();
  }
  return std::sqrt(squared);
}

template <typename Scalar>
Adam<Scalar>::Adam(Eigen::Index parameter_count, const AdamConfig& config)
    : config_(config), m_(Vector::Zero(parameter_count)), v_(Vector::Zero(parameter_count)) {
  if (!(config_.learning_rate >= 0)) {
    throw std::invalid_argument(
        config_error("adam.learning_rate", "must be >= 0", config_.learning_rate));
  }
  if (!(config_.beta1 >= 0 && config_.beta1 < 1)) {
    throw std::invalid_argument(config_error("adam.beta1", "must be in [0, 1)", config_.beta1));
  }
  if (!(config_.beta2 >= 0 && config_.beta2 < 1)) {
    throw std::invalid_argument(config_error("adam.beta2", "must be in [0, 1)", config_.beta2));
  }
  if (!(config_.epsilon > 0)) {
    throw std::invalid_argument(config_error("adam.epsilon", "must be > 0", config_.epsilon));
  }
}

template <typename Scalar>
Scalar Adam<Scalar>::step(std::span<const ParameterBlock<Scalar>> blocks) {
  Eigen::Index total = 0;
  for (const ParameterBlock<Scalar>& b : blocks) total += b.size;
  if (total != parameter_count()) {
    throw std::invalid_argument("Adam::step: blocks hold " + std::to_string(total) +
                                " parameters, the optimizer " + std::to_string(parameter_count()));
  }
  const Scalar norm = global_gradient_norm(blocks);
  // torch's clip_grad_norm_: scale by max / (norm + 1e-6) when the norm exceeds max.
  Scalar clip = 1;
  if (config_.max_grad_norm > 0 && norm > Scalar(config_.max_grad_norm)) {
    clip = Scalar(config_.max_grad_norm / (static_cast<double>(norm) + 1e-6));
  }
  ++t_;
  const double bias1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double bias2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  const Scalar beta1 = Scalar(config_.beta1);
  const Scalar beta2 = Scalar(config_.beta2);
  const Scalar step_size = Scalar(config_.learning_rate / bias1);
  const Scalar inv_sqrt_bias2 = Scalar(1.0 / std::sqrt(bias2));
  const Scalar eps = Scalar(config_.epsilon);

  Eigen::Index offset = 0;
  for (const ParameterBlock<Scalar>& b : blocks) {
    auto g = Eigen::Map<const Vector>(b.gradients, b.size).array() * clip;
    auto m = m_.segment(offset, b.size).array();
    auto v = v_.segment(offset, b.size).array();
    m = beta1 * m + (Scalar(1) - beta1) * g;
    v = beta2 * v + (Scalar(1) - beta2) * g.square();
    Eigen::Map<Vector>(b.values, b.size).array() -=
        step_size * m / (v.sqrt() * inv_sqrt_bias2 + eps);
    offset += b.size;
  }
  return norm;
}

template <typename Scalar>
Scalar Adam<Scalar>::step(Mlp<Scalar>& net, const MlpGradients<Scalar>& gradients) {
  const ParameterBlock<Scalar> block = parameter_block(net, gradients);
  return step(std::span<const ParameterBlock<Scalar>>(&block, 1));
}

template <typename Scalar>
void Adam<Scalar>::restore(std::span<const Scalar> first_moment,
                           std::span<const Scalar> second_moment, std::int64_t step_count) {
  if (static_cast<Eigen::Index>(first_moment.size()) != parameter_count() ||
      static_cast<Eigen::Index>(second_moment.size()) != parameter_count()) {
    throw std::invalid_argument("Adam::restore: moments of " + std::to_string(first_moment.size()) +
                                " and " + std::to_string(second_moment.size()) +
                                " values, the optimizer has " + std::to_string(parameter_count()));
  }
  if (step_count < 0) {
    throw std::invalid_argument("Adam::restore: step_count must be >= 0 (got " +
                                std::to_string(step_count) + ")");
  }
  m_ = Eigen::Map<const Vector>(first_moment.data(), parameter_count());
  v_ = Eigen::Map<const Vector>(second_moment.data(), parameter_count());
  t_ = step_count;
}

template class MlpGradients<float>;
template class MlpGradients<double>;
template class Mlp<float>;
template class Mlp<double>;
template class Adam<float>;
template class Adam<double>;
template float global_gradient_norm<float>(std::span<const ParameterBlock<float>>);
template double global_gradient_norm<double>(std::span<const ParameterBlock<double>>);

}  // namespace foos::learning
