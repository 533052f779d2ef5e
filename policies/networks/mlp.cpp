#include "policies/networks/mlp.h"

#include <fmt/format.h>

#include <cmath>

namespace guidedrl {

namespace {

// A layer wider than 4096 or a network deeper than 16 hidden layers is far beyond a controller's
// needs, and its updates' work and memory grow with width squared times depth.
constexpr double kMaxWidth = 4096;
constexpr size_t kMaxHiddenLayers = 16;

const std::vector<std::string> kActivationNames = {"leaky_relu", "relu", "tanh"};
const std::vector<std::string> kInitializationNames = {"torch_default", "xavier_uniform",
                                                       "orthogonal"};

void orthogonal_(torch::Tensor& weight, double gain, torch::Generator& generator) {
  const bool wide = weight.size(0) < weight.size(1);
  torch::Tensor normal = torch::empty(wide ? weight.t().sizes() : weight.sizes());
  normal.normal_(0.0, 1.0, generator);
  auto [q, r] = at::linalg_qr(normal, "reduced");
  q.mul_(r.diagonal().sign());  // makes the decomposition unique, hence the draw uniform
  weight.copy_(wide ? q.t() : q).mul_(gain);
}

// In place: MlpImpl::forward says why autograd allows it.
void activate_(torch::Tensor& x, Activation activation) {
  switch (activation) {
    case Activation::kLeakyRelu:
      torch::leaky_relu_(x, kLeakyReluSlope);
      return;
    case Activation::kRelu:
      torch::relu_(x);
      return;
    case Activation::kTanh:
      torch::tanh_(x);
      return;
  }
}

// The gain torch.nn.init.calculate_gain recommends for the activation.
double activation_gain(Activation activation) {
  switch (activation) {
    case Activation::kLeakyRelu:
      return std::sqrt(2.0 / (1.0 + kLeakyReluSlope * kLeakyReluSlope));
    case Activation::kRelu:
      return std::sqrt(2.0);
    case Activation::kTanh:
      return 5.0 / 3.0;
  }
  return 1.0;
}

}  // namespace

MlpOptions MlpOptions::from_config(ConfigReader& block, const MlpOptions& defaults) {
  MlpOptions o;
  const std::vector<double> widths =
      block.numbers("widths", std::vector<double>(defaults.widths.begin(), defaults.widths.end()),
                    std::nullopt, Range::closed(1, kMaxWidth));
  o.widths.clear();
  for (double w : widths) {
    if (std::floor(w) != w) block.fail("widths", "expected a list of positive integers");
    o.widths.push_back(static_cast<int64_t>(w));
  }
  if (o.widths.empty()) block.fail("widths", "expected at least one hidden layer width");
  if (o.widths.size() > kMaxHiddenLayers) {
    block.fail("widths", fmt::format("{} hidden layers; expected at most {}", o.widths.size(),
                                     kMaxHiddenLayers));
  }
  const std::string fallback = kActivationNames[static_cast<size_t>(defaults.activation)];
  const std::string name = block.string("activation", fallback, kActivationNames);
  o.activation = static_cast<Activation>(
      std::find(kActivationNames.begin(), kActivationNames.end(), name) - kActivationNames.begin());
  return o;
}

Initialization read_initialization(ConfigReader& block, const std::string& key,
                                   Initialization fallback) {
  const std::string name =
      block.string(key, kInitializationNames[static_cast<size_t>(fallback)], kInitializationNames);
  return static_cast<Initialization>(
      std::find(kInitializationNames.begin(), kInitializationNames.end(), name) -
      kInitializationNames.begin());
}

MlpImpl::MlpImpl(int64_t input_dim, const MlpOptions& options, int64_t output_dim)
    : activation_(options.activation), has_output_(output_dim > 0) {
  std::vector<int64_t> sizes = {input_dim};
  sizes.insert(sizes.end(), options.widths.begin(), options.widths.end());
  if (has_output_) sizes.push_back(output_dim);
  for (size_t i = 0; i + 1 < sizes.size(); ++i) {
    layers_.push_back(
        register_module("linear" + std::to_string(i), torch::nn::Linear(sizes[i], sizes[i + 1])));
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  const size_t hidden = has_output_ ? layers_.size() - 1 : layers_.size();
  for (size_t i = 0; i < layers_.size(); ++i) {
    x = layers_[i]->forward(x);
    // The linear layer's backward needs its input, not its output, so activating in place is
    // safe for autograd and saves one buffer per layer.
    if (i < hidden) activate_(x, activation_);
  }
  return x;
}

void MlpImpl::initialize(Initialization initialization, torch::Generator& generator) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < layers_.size(); ++i) {
    torch::Tensor weight = layers_[i]->weight;
    torch::Tensor bias = layers_[i]->bias;
    const double fan_in = static_cast<double>(weight.size(1));
    const double fan_out = static_cast<double>(weight.size(0));
    const bool output = has_output_ && i + 1 == layers_.size();
    const double gain = output ? 1.0 : activation_gain(activation_);
    switch (initialization) {
      case Initialization::kTorchDefault: {
        const double bound = 1.0 / std::sqrt(fan_in);
        weight.uniform_(-bound, bound, generator);
        bias.uniform_(-bound, bound, generator);
        break;
      }
      case Initialization::kXavierUniform: {
        const double bound = gain * std::sqrt(6.0 / (fan_in + fan_out));
        weight.uniform_(-bound, bound, generator);
        bias.zero_();
        break;
      }
      case Initialization::kOrthogonal:
        orthogonal_(weight, gain, generator);
        bias.zero_();
        break;
    }
  }
}

int64_t MlpImpl::multiply_adds() const {
  int64_t total = 0;
  for (const auto& layer : layers_) total += layer->weight.numel();
  return total;
}

}  // namespace guidedrl
