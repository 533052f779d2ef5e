#pragma once

#include <torch/torch.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/lac/lac_base.h"
#include "policies/fused/mlp_pass.h"
#include "policies/fused/squashed_gaussian_pass.h"
#include "policies/optim/flat_adam.h"

namespace guidedrl {

// Critic target y = c + γ (1 - d) L'(s', a''), each of the n rows.
void lyapunov_target(const float* cost, const float* done, const float* next_lyapunov, int64_t n,
                     double gamma, float* target);
// Lyapunov decrease Δ = mean(L(s', ã') - L(s, a) + α3 c) over the n rows. In the actor loss only
// L(s', ã') carries gradient (LacAgent::update applies it by hand).
double lyapunov_decrease(const float* next_lyapunov, const float* lyapunov, const float* cost,
                         int64_t n, double alpha3);

// LAC's fused update: hand-written passes (MlpPass, SquashedGaussianPass) and FlatAdam, held to
// LacAutogradAgent by tests/agent_reference_test.cpp. It implements LacOptions' defaults only
// (LacOptions::unfused_keys).
class LacAgent : public LacBase {
 public:
  LacAgent(const AgentSpec& spec, const LacOptions& options);

  // Stats: critic_loss, actor_loss, lyapunov (mean L(s, a)), lyapunov_decrease (Δ), entropy
  // (-mean log π), lambda_loss, entropy_weight_loss, and lambda and entropy_weight after the step.
  UpdateStats update() override;
  std::string backend() const override { return "fused"; }
  std::optional<double> update_flops() const override;

 private:
  FlatAdam actor_optimizer_, critic_optimizer_;
  FlatParameters target_critic_parameters_, target_actor_parameters_;
  torch::Tensor target_noise_;  // [B, action_dim]
  torch::Tensor actor_noise_;   // [2B, action_dim]: rows for s, then for s'
  // The update's hand-written passes and their buffers, allocated once.
  MlpPass actor_pass_, target_actor_pass_, critic_pass_, target_critic_pass_;
  SquashedGaussianPass actor_sample_, target_sample_;
  std::vector<float> actor_input_;         // [2B, obs]: s, then s'
  std::vector<float> joint_, next_joint_;  // [B, obs + A]: (s, a) and (s', a')
  std::vector<float> target_, lyapunov_, next_lyapunov_, current_lyapunov_, d_lyapunov_;  // [B]
  std::vector<float> d_critic_;                         // [B, critic output]
  std::vector<float> d_action_, d_log_prob_, d_heads_;  // [2B, A], [2B], [2B, 2A]
};

}  // namespace guidedrl
