#pragma once

#include <torch/torch.h>

#include "policies/networks/mlp.h"

namespace guidedrl {

struct SquashedGaussianOptions {
  MlpOptions network;
  double log_std_min = -10.0;  // clamp of the log-std head
  double log_std_max = 1.0;

  // Reads an actor block: widths, activation, log_std_min, log_std_max.
  static SquashedGaussianOptions from_config(ConfigReader& block,
                                             const SquashedGaussianOptions& defaults);
};

// log(1 - tanh²(u)) in the exact, stable form 2 (log 2 - u - softplus(-2u)), finite for any u.
torch::Tensor tanh_log_det(const torch::Tensor& u);

// log π(a|s) of a = tanh(u), u ~ N(mean, exp(log_std)), summed over the last dimension.
torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                                         const torch::Tensor& log_std);

// The tanh-squashed Gaussian policy: an MLP whose output layer holds the mean and the log-std
// (one matrix for both heads), actions in (-1, 1)^action_dim.
class SquashedGaussianActorImpl : public torch::nn::Module {
 public:
  struct Sample {
    torch::Tensor action;    // tanh(u), [B, action_dim]
    torch::Tensor log_prob;  // [B]
  };

  SquashedGaussianActorImpl(int64_t observation_dim, int64_t action_dim,
                            const SquashedGaussianOptions& options);

  // Mean and clamped log-std, each [B, action_dim].
  std::pair<torch::Tensor, torch::Tensor> distribution(const torch::Tensor& observation);
  // Reparameterised sample u = mean + std · noise, with noise ~ N(0, I) of shape [B, action_dim].
  Sample sample(const torch::Tensor& observation, const torch::Tensor& noise);
  // tanh(mean).
  torch::Tensor deterministic(const torch::Tensor& observation);

  Mlp& network() { return network_; }
  const Mlp& network() const { return network_; }
  int64_t action_dim() const { return action_dim_; }
  const SquashedGaussianOptions& options() const { return options_; }

 private:
  Mlp network_;
  int64_t action_dim_;
  SquashedGaussianOptions options_;
};
TORCH_MODULE(SquashedGaussianActor);

}  // namespace guidedrl
