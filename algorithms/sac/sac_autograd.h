#pragma once

#include <torch/torch.h>

#include "algorithms/sac/sac_base.h"

namespace guidedrl {

// SAC v2 written as LacAutogradAgent writes LAC (the reference update, on autograd, with every
// SacOptions switch); the fused SacAgent follows it to float rounding.
class SacAutogradAgent : public SacBase {
 public:
  SacAutogradAgent(const AgentSpec& spec, const SacOptions& options);

  // The pieces of update() on a given batch and N(0, 1) noise [B, A]:
  // y = r̃ + γ (1 - d) (Q̄(s', a') - β_H log π(a'|s')) with a' ~ π(s'), no graph;
  torch::Tensor critic_target(const ReplayBatch& batch, const torch::Tensor& noise);
  // Σ_j mean((Q_j(s, a) - y)²) over the critics trained;
  torch::Tensor critic_loss(const ReplayBatch& batch, const torch::Tensor& target);
  // mean(sg(β_H) log π(ã|s) - Q(s, ã)), with Q(s, ã) and log π(ã|s) [B].
  struct ActorLoss {
    torch::Tensor loss, q, log_prob;
  };
  ActorLoss actor_loss(const ReplayBatch& batch, const torch::Tensor& noise);
  // Stats as SacAgent's: critic_loss, actor_loss, q (mean Q on the actor's actions), entropy
  // (-mean log π), entropy_weight_loss, and entropy_weight after the step.
  UpdateStats update() override;

 private:
  // Q(s, a) = min(Q1, Q2)(s, a) of `critic`, or Q1(s, a) alone without twin critics.
  torch::Tensor q_value(TwinQCritic& critic, const torch::Tensor& observation,
                        const torch::Tensor& action) const;

  torch::optim::Adam actor_optimizer_, critic_optimizer_;
};

}  // namespace guidedrl
