#pragma once

#include <torch/torch.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/sac/sac_base.h"
#include "policies/fused/mlp_pass.h"
#include "policies/fused/squashed_gaussian_pass.h"
#include "policies/optim/flat_adam.h"

namespace guidedrl {

// Soft target y = r + γ (1 - d) (min(Q̄1, Q̄2)(s', a') - β_H log π(a'|s')), each of the n rows.
void soft_q_target(const float* reward, const float* done, const float* next_q1,
                   const float* next_q2, const float* next_log_prob, int64_t n,
                   double entropy_weight, double gamma, float* target);

// SAC's fused update: hand-written passes (MlpPass, SquashedGaussianPass) and FlatAdam, held to
// SacAutogradAgent by tests/agent_reference_test.cpp. It implements SacOptions' defaults only
// (SacOptions::unfused_keys).
class SacAgent : public SacBase {
 public:
  SacAgent(const AgentSpec& spec, const SacOptions& options);

  // Stats: critic_loss, actor_loss, q (mean min Q on the actor's actions), entropy
  // (-mean log π), entropy_weight_loss, and entropy_weight after the step.
  UpdateStats update() override;
  std::string backend() const override { return "fused"; }
  std::optional<double> update_flops() const override;

 private:
  FlatAdam actor_optimizer_, critic_optimizer_;
  FlatParameters target_critic_parameters_;
  torch::Tensor target_noise_, actor_noise_;  // [B, action_dim] each
  // The update's hand-written passes and their buffers, allocated once.
  MlpPass actor_pass_, q1_pass_, q2_pass_, target_q1_pass_, target_q2_pass_;
  SquashedGaussianPass actor_sample_, target_sample_;
  std::vector<float> joint_, next_joint_;                 // [B, obs + A]
  std::vector<float> target_, d_q1_, d_q2_, d_log_prob_;  // [B]
  std::vector<float> d_action_, d_action2_, d_heads_;     // [B, A], [B, A], [B, 2A]
};

}  // namespace guidedrl
