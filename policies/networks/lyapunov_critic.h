#pragma once

#include <torch/torch.h>

#include "policies/networks/mlp.h"

namespace guidedrl {

// The Lyapunov critic of LAC: L(s, a) = Σ_j h_j(s, a)², h = the last hidden layer (activated) of
// an MLP on [s, a], so L >= 0 by construction.
class LyapunovCriticImpl : public torch::nn::Module {
 public:
  LyapunovCriticImpl(int64_t observation_dim, int64_t action_dim, const MlpOptions& options);

  // [B] from observation [B, obs_dim] and action [B, action_dim].
  torch::Tensor forward(const torch::Tensor& observation, const torch::Tensor& action);

  Mlp& network() { return network_; }
  const Mlp& network() const { return network_; }

 private:
  Mlp network_;
};
TORCH_MODULE(LyapunovCritic);

}  // namespace guidedrl
