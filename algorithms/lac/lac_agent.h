#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "policies/dual_variable.h"
#include "policies/networks/lyapunov_critic.h"
#include "policies/networks/mlp_pass.h"
#include "policies/networks/squashed_gaussian_pass.h"
#include "policies/off_policy_agent.h"

namespace guidedrl {

// LAC (Han et al. 2020) as algorithms.md describes it, registered as "lac".
struct LacOptions {
  OffPolicyOptions common = defaults();
  double alpha3 = 0.995;  // weight of the cost in the Lyapunov decrease (released code)
  double lambda = 1.0;    // initial multiplier λ, clipped to [0, 1]

  // The paper's values, with its released code's where the two differ (paper-method §6).
  static OffPolicyOptions defaults();
  static LacOptions from_config(ConfigReader& block, const AgentSpec& spec);
};

// Critic target y = c + γ (1 - d) L'(s', a''), each of the n rows.
void lyapunov_target(const float* cost, const float* done, const float* next_lyapunov, int64_t n,
                     double gamma, float* target);
// Lyapunov decrease Δ = mean(L(s', ã') - L(s, a) + α3 c) over the n rows. In the actor loss only
// L(s', ã') carries gradient (LacAgent::update applies it by hand).
double lyapunov_decrease(const float* next_lyapunov, const float* lyapunov, const float* cost,
                         int64_t n, double alpha3);

class LacAgent : public OffPolicyAgent {
 public:
  LacAgent(const AgentSpec& spec, const LacOptions& options);
  static std::unique_ptr<Agent> create(ConfigReader& block, const AgentSpec& spec);

  // Stats: critic_loss, actor_loss, lyapunov (mean L(s, a)), lyapunov_decrease (Δ), entropy
  // (-mean log π), lambda_loss, entropy_weight_loss, and lambda and entropy_weight after the step.
  UpdateStats update() override;
  double update_flops() const override;

  LyapunovCritic& critic() { return critic_; }
  LyapunovCritic& target_critic() { return target_critic_; }
  SquashedGaussianActor& target_actor() { return target_actor_; }
  double lambda() const { return lambda_.value(); }

 protected:
  std::string algorithm() const override { return "lac"; }
  void save_state(torch::serialize::OutputArchive& archive) const override;
  void load_state(torch::serialize::InputArchive& archive) override;

 private:
  LacOptions lac_;
  LyapunovCritic critic_;
  LyapunovCritic target_critic_;
  SquashedGaussianActor target_actor_;
  FlatAdam critic_optimizer_;
  FlatParameters target_critic_parameters_, target_actor_parameters_;
  DualVariable lambda_;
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
