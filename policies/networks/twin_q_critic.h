#pragma once

#include <torch/torch.h>

#include "policies/networks/mlp.h"

namespace guidedrl {

// Two independent Q networks on [s, a] with a linear output (SAC's clipped double Q).
class TwinQCriticImpl : public torch::nn::Module {
 public:
  TwinQCriticImpl(int64_t observation_dim, int64_t action_dim, const MlpOptions& options);

  // Q1 and Q2, each [B].
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& observation,
                                                  const torch::Tensor& action);

  Mlp& q1() { return q1_; }
  Mlp& q2() { return q2_; }
  const Mlp& q1() const { return q1_; }
  const Mlp& q2() const { return q2_; }

 private:
  Mlp q1_, q2_;
};
TORCH_MODULE(TwinQCritic);

}  // namespace guidedrl
