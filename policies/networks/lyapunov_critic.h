#pragma once

#include <torch/torch.h>

#include "policies/networks/mlp.h"

namespace guidedrl {

// How the critic's network gives L (agent.lyapunov_output).
enum class LyapunovOutput {
  kSumOfSquares,  // L = Σ_j h_j², h the last hidden layer (activated): the paper's, L >= 0
  kScalar,        // L = z, z a linear output layer of width 1 on h
  kSoftplus,      // L = softplus(z), L > 0
};

// The Lyapunov critic of LAC: L(s, a) from an MLP on [s, a], by default Σ_j h_j(s, a)² of its
// last hidden layer h, so that L >= 0 by construction.
class LyapunovCriticImpl : public torch::nn::Module {
 public:
  LyapunovCriticImpl(int64_t observation_dim, int64_t action_dim, const MlpOptions& options,
                     LyapunovOutput output = LyapunovOutput::kSumOfSquares);

  // [B] from observation [B, obs_dim] and action [B, action_dim].
  torch::Tensor forward(const torch::Tensor& observation, const torch::Tensor& action);

  Mlp& network() { return network_; }
  const Mlp& network() const { return network_; }

 private:
  Mlp network_;
  LyapunovOutput output_;
};
TORCH_MODULE(LyapunovCritic);

}  // namespace guidedrl
