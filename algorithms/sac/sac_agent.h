#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "policies/networks/mlp_pass.h"
#include "policies/networks/squashed_gaussian_pass.h"
#include "policies/networks/twin_q_critic.h"
#include "policies/off_policy_agent.h"

namespace guidedrl {

// SAC v2 with automatic entropy tuning (Haarnoja et al. 2018), registered as "sac".
// SAC v2's defaults are OffPolicyOptions' own: lr 3e-4, γ 0.99, batch 256, 2 × 256 ReLU,
// τ 0.005, log-std in [-20, 2], bootstrap on truncation.
struct SacOptions {
  OffPolicyOptions common;

  static SacOptions from_config(ConfigReader& block, const AgentSpec& spec);
};

// Soft target y = r + γ (1 - d) (min(Q̄1, Q̄2)(s', a') - β_H log π(a'|s')), each of the n rows.
void soft_q_target(const float* reward, const float* done, const float* next_q1,
                   const float* next_q2, const float* next_log_prob, int64_t n,
                   double entropy_weight, double gamma, float* target);

class SacAgent : public OffPolicyAgent {
 public:
  SacAgent(const AgentSpec& spec, const SacOptions& options);
  static std::unique_ptr<Agent> create(ConfigReader& block, const AgentSpec& spec);

  // Stats: critic_loss, actor_loss, q (mean min Q on the actor's actions), entropy
  // (-mean log π), entropy_weight_loss, and entropy_weight after the step.
  UpdateStats update() override;
  double update_flops() const override;

  TwinQCritic& critic() { return critic_; }
  TwinQCritic& target_critic() { return target_critic_; }

 protected:
  std::string algorithm() const override { return "sac"; }
  void save_state(torch::serialize::OutputArchive& archive) const override;
  void load_state(torch::serialize::InputArchive& archive) override;

 private:
  TwinQCritic critic_;
  TwinQCritic target_critic_;
  FlatAdam critic_optimizer_;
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
