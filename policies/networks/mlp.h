#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

enum class Activation { kLeakyRelu, kRelu, kTanh };

// How the weights of a fresh network are drawn. Biases: torch's default draws them too; the
// others start them at zero.
enum class Initialization {
  kTorchDefault,   // U(±1/√fan_in) for weights and biases, as torch.nn.Linear
  kXavierUniform,  // U(±gain·√(6/(fan_in+fan_out)))
  kOrthogonal,     // orthogonal rows/columns scaled by gain
};

constexpr double kLeakyReluSlope = 0.01;  // torch's default negative slope

// Hidden layers of a network block (e.g. agent.actor).
struct MlpOptions {
  std::vector<int64_t> widths = {256, 256, 256};
  Activation activation = Activation::kLeakyRelu;

  // Reads `widths` and `activation`, defaulting to `defaults`.
  static MlpOptions from_config(ConfigReader& block, const MlpOptions& defaults);
};

// Reads an initialisation name ("torch_default" | "xavier_uniform" | "orthogonal").
Initialization read_initialization(ConfigReader& block, const std::string& key,
                                   Initialization fallback);

// Linear layers input -> widths[0] -> ... -> widths[n-1] with the activation after each, then
// (when output_dim > 0) a linear output layer.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t input_dim, const MlpOptions& options, int64_t output_dim);

  torch::Tensor forward(torch::Tensor x);
  // Redraws every parameter from `generator` (hidden layers with the activation's gain, the
  // output layer with gain 1).
  void initialize(Initialization initialization, torch::Generator& generator);

  const std::vector<torch::nn::Linear>& layers() const { return layers_; }
  Activation activation() const { return activation_; }
  bool has_output_layer() const { return has_output_; }
  int64_t input_dim() const { return layers_.front()->options.in_features(); }
  int64_t output_dim() const { return layers_.back()->options.out_features(); }
  // Multiply-adds of one forward pass for one sample (Σ in·out over the layers).
  int64_t multiply_adds() const;

 private:
  std::vector<torch::nn::Linear> layers_;
  Activation activation_;
  bool has_output_;
};
TORCH_MODULE(Mlp);

}  // namespace guidedrl
