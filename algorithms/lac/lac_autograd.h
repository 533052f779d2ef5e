#pragma once

#include <torch/torch.h>

#include "algorithms/lac/lac_base.h"

namespace guidedrl {

// LAC on LibTorch autograd: torch::nn modules, every loss a tensor expression, torch::optim::Adam
// stepping on .grad. The reference LAC, and the template for a new algorithm; it implements
// every LacOptions switch. From the same seed it follows the fused LacAgent's trajectory to float
// rounding (same initialisation, batches, noise, learning rates, multipliers and Polyak).
class LacAutogradAgent : public LacBase {
 public:
  LacAutogradAgent(const AgentSpec& spec, const LacOptions& options);

  // Stats as LacAgent's: critic_loss, actor_loss, lyapunov (mean L(s, a)), lyapunov_decrease (Δ),
  // entropy (-mean log π), lambda after the step and lambda_loss (when λ is learned), and
  // entropy_weight after the step and entropy_weight_loss (with actor_entropy).
  UpdateStats update() override;

  // The update's pieces on a given batch and N(0, 1) noise, in the order update() takes them.
  // y = c̃ + γ (1 - d) L_φ'(s', a''), a'' ~ π(s') on `noise` [B, A]; no graph.
  torch::Tensor critic_target(const ReplayBatch& batch, const torch::Tensor& noise);
  struct ActorLoss {
    torch::Tensor loss;               // J_π
    torch::Tensor lyapunov_decrease;  // Δ
    torch::Tensor log_prob;           // log π(ã|s), [B]
  };
  // J_π on `noise` [2B, A]: rows for s, then for s'.
  ActorLoss actor_loss(const ReplayBatch& batch, const torch::Tensor& noise);

 private:
  // The cost as the learner sees it, c̃ = cost_scale · c.
  torch::Tensor scaled_cost(const ReplayBatch& batch) const;

  torch::optim::Adam actor_optimizer_, critic_optimizer_;
};

}  // namespace guidedrl
