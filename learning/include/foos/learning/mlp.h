// A multilayer perceptron in Eigen with a batched forward and backward pass and Adam: the
// network core of the PPO learners (policy and value networks, paper 001: 4 x 256).
//
// Model and data apart, as in MuJoCo: `Mlp` holds the parameters, `MlpWorkspace` the
// activations of one forward pass (one per thread or per batch role: rollout, minibatch),
// `MlpGradients` the accumulated dLoss/dParameters. Parameters and gradients are each one flat
// vector, so checkpoints, Adam and the global gradient norm see them as one block; layer weights
// and biases are views into it. Scalar is float for training, double for the gradient check.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace foos::learning {

enum class Activation { kTanh, kRelu };

enum class Init {
  kOrthogonal,    // orthogonal rows or columns scaled by the layer's gain (PPO practice)
  kScaledUniform  // U(-gain/sqrt(fan_in), gain/sqrt(fan_in))
};

struct MlpConfig {
  std::vector<int> layer_sizes;               // input, hidden..., output; at least input and output
  Activation activation = Activation::kTanh;  // hidden layers; the output layer is linear
  Init init = Init::kOrthogonal;
  double hidden_gain = 1.4142135623730951;  // sqrt(2)
  // 0.01 for a policy head (near-uniform initial policy), 1 for a value head.
  double output_gain = 1.0;
  std::uint64_t seed = 0;
};

// Where one linear layer's weights (rows = outputs x cols = inputs, column-major) and bias
// live in a flat parameter or gradient vector.
struct LayerLayout {
  Eigen::Index rows = 0;
  Eigen::Index cols = 0;
  Eigen::Index weight_offset = 0;
  Eigen::Index bias_offset = 0;
};

template <typename Scalar>
using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

template <typename Scalar>
class Mlp;

// dLoss/dParameters, laid out as the network's flat parameter vector. Backward passes add to it.
template <typename Scalar>
class MlpGradients {
 public:
  using Matrix = MatrixX<Scalar>;
  using Vector = VectorX<Scalar>;

  MlpGradients() = default;
  explicit MlpGradients(const Mlp<Scalar>& net);

  void set_zero() { flat_.setZero(); }
  Scalar norm() const { return flat_.norm(); }

  Eigen::Map<Matrix> weight(int layer) {
    const LayerLayout& l = layout_[layer];
    return {flat_.data() + l.weight_offset, l.rows, l.cols};
  }
  Eigen::Map<const Matrix> weight(int layer) const {
    const LayerLayout& l = layout_[layer];
    return {flat_.data() + l.weight_offset, l.rows, l.cols};
  }
  Eigen::Map<Vector> bias(int layer) {
    const LayerLayout& l = layout_[layer];
    return {flat_.data() + l.bias_offset, l.rows};
  }
  Eigen::Map<const Vector> bias(int layer) const {
    const LayerLayout& l = layout_[layer];
    return {flat_.data() + l.bias_offset, l.rows};
  }

  const Vector& flat() const { return flat_; }
  Vector& flat() { return flat_; }

 private:
  std::vector<LayerLayout> layout_;
  Vector flat_;
};

// The activations of one forward pass, kept for the backward pass. Buffers grow to the largest
// batch seen and are then reused: a fixed batch size allocates nothing after the first call.
template <typename Scalar>
class MlpWorkspace {
 public:
  using Matrix = MatrixX<Scalar>;

  // The last forward pass's output (output size x batch).
  Eigen::Map<const Matrix> output() const {
    const Matrix& a = activations_.back();
    return {a.data(), a.rows(), batch_};
  }
  Eigen::Index batch() const { return batch_; }

 private:
  friend class Mlp<Scalar>;
  // computed by Mlp::forward: [0] the input, [l + 1] the output of layer l (after activation
  // for hidden layers); columns beyond batch_ are spare capacity.
  std::vector<Matrix> activations_;
  // scratch of Mlp::backward: two ping-pong buffers of dLoss/d(pre-activation)
  Matrix delta_[2];
  Eigen::Index batch_ = 0;
};

template <typename Scalar>
class Mlp {
 public:
  using Matrix = MatrixX<Scalar>;
  using Vector = VectorX<Scalar>;

  // Throws std::invalid_argument naming the field for a bad config.
  explicit Mlp(const MlpConfig& config);

  const MlpConfig& config() const { return config_; }
  int input_size() const { return config_.layer_sizes.front(); }
  int output_size() const { return config_.layer_sizes.back(); }
  int num_layers() const { return static_cast<int>(layout_.size()); }  // linear layers
  Eigen::Index parameter_count() const { return parameters_.size(); }
  const std::vector<LayerLayout>& layout() const { return layout_; }

  // input: input size x batch, one sample per column. Returns the output (output size x batch),
  // a view into the workspace valid until its next forward pass.
  Eigen::Map<const Matrix> forward(const Eigen::Ref<const Matrix>& input,
                                   MlpWorkspace<Scalar>& workspace) const;

  // Adds dLoss/dParameters to `gradients` for the batch of the workspace's last forward pass.
  // d_output: dLoss/dOutput, output size x batch.
  void backward(const Eigen::Ref<const Matrix>& d_output, MlpWorkspace<Scalar>& workspace,
                MlpGradients<Scalar>& gradients) const;

  // All parameters, layer by layer: weights (column-major), then bias.
  const Vector& parameters() const { return parameters_; }
  Vector& mutable_parameters() { return parameters_; }
  // Throws std::invalid_argument if the size differs from parameter_count().
  void set_parameters(std::span<const Scalar> values);

  Eigen::Map<Matrix> weight(int layer) {
    const LayerLayout& l = layout_[layer];
    return {parameters_.data() + l.weight_offset, l.rows, l.cols};
  }
  Eigen::Map<const Matrix> weight(int layer) const {
    const LayerLayout& l = layout_[layer];
    return {parameters_.data() + l.weight_offset, l.rows, l.cols};
  }
  Eigen::Map<Vector> bias(int layer) {
    const LayerLayout& l = layout_[layer];
    return {parameters_.data() + l.bias_offset, l.rows};
  }
  Eigen::Map<const Vector> bias(int layer) const {
    const LayerLayout& l = layout_[layer];
    return {parameters_.data() + l.bias_offset, l.rows};
  }

 private:
  MlpConfig config_;
  std::vector<LayerLayout> layout_;
  Vector parameters_;
};

struct AdamConfig {
  double learning_rate = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  // 1e-8: Kingma & Ba's and torch's default, which ML-Agents' PPO uses (it passes no eps).
  // OpenAI baselines' PPO uses 1e-5.
  double epsilon = 1e-8;
  // Global gradient-norm clipping over all blocks of a step; <= 0 turns it off. ML-Agents does
  // not clip; baselines / Stable-Baselines3 PPO clip at 0.5.
  double max_grad_norm = 0.0;
};

// One contiguous run of parameters and its gradients, as Adam sees it.
template <typename Scalar>
struct ParameterBlock {
  Scalar* values;
  const Scalar* gradients;
  Eigen::Index size;
};

template <typename Scalar>
ParameterBlock<Scalar> parameter_block(Mlp<Scalar>& net, const MlpGradients<Scalar>& gradients) {
  return {net.mutable_parameters().data(), gradients.flat().data(), net.parameter_count()};
}

// The L2 norm of all the blocks' gradients together.
template <typename Scalar>
Scalar global_gradient_norm(std::span<const ParameterBlock<Scalar>> blocks);

// Adam over one or more parameter blocks (e.g. policy net, value net, log std), as torch's Adam
// over a parameter list: its moments are one flat vector over the blocks in the given order.
template <typename Scalar>
class Adam {
 public:
  using Vector = VectorX<Scalar>;

  explicit Adam(Eigen::Index parameter_count, const AdamConfig& config = {});

  // One update. The blocks' total size must equal parameter_count (throws otherwise). Returns
  // the global gradient norm before clipping.
  Scalar step(std::span<const ParameterBlock<Scalar>> blocks);
  Scalar step(Mlp<Scalar>& net, const MlpGradients<Scalar>& gradients);

  const AdamConfig& config() const { return config_; }
  void set_learning_rate(double learning_rate) { config_.learning_rate = learning_rate; }

  // State for checkpoints.
  Eigen::Index parameter_count() const { return m_.size(); }
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }
  std::int64_t step_count() const { return t_; }
  // Throws std::invalid_argument on a size mismatch or a negative step count.
  void restore(std::span<const Scalar> first_moment, std::span<const Scalar> second_moment,
               std::int64_t step_count);

 private:
  AdamConfig config_;
  Vector m_;
  Vector v_;
  std::int64_t t_ = 0;
};

extern template class MlpGradients<float>;
extern template class MlpGradients<double>;
extern template class Mlp<float>;
extern template class Mlp<double>;
extern template class Adam<float>;
extern template class Adam<double>;
extern template float global_gradient_norm<float>(std::span<const ParameterBlock<float>>);
extern template double global_gradient_norm<double>(std::span<const ParameterBlock<double>>);

}  // namespace foos::learning
