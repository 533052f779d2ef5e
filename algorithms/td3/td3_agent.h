#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "algorithms/common/checkpoint_parts.h"
#include "algorithms/common/off_policy_agent.h"
#include "algorithms/common/off_policy_options.h"
#include "policies/networks/mlp.h"
#include "policies/networks/twin_q_critic.h"

namespace guidedrl {

// TD3 (Fujimoto et al. 2018), registered as "td3": twin critics, target policy smoothing, delayed
// actor updates and a deterministic tanh actor. With twin_critics false, policy_delay 1 and
// target_noise 0 it is DDPG (Lillicrap et al. 2016) as Stable-Baselines3 runs it, registered as
// "ddpg" with those defaults.
struct Td3Options {
  OffPolicyOptions common;  // lr 3e-4, γ 0.99, τ 0.005, batch 256, 2 × 256 ReLU critics
  MlpOptions actor = {{256, 256}, Activation::kRelu};
  double exploration_noise = 0.1;  // σ of the Gaussian action noise, in units of action_scale
  double target_noise = 0.2;       // σ of the target policy smoothing noise; 0: no smoothing
  double target_noise_clip = 0.5;  // the smoothing noise is clipped to ±this
  int policy_delay = 2;            // critic updates per actor (and target) update
  bool twin_critics = true;        // clipped double Q; false: Q1 alone

  static Td3Options td3_defaults() { return {}; }
  static Td3Options ddpg_defaults();
  static Td3Options from_config(ConfigReader& block, const AgentSpec& spec,
                                const Td3Options& defaults);
};

class Td3Agent : public OffPolicyAgent {
 public:
  // `algorithm` is the registered name ("td3" or "ddpg"): a checkpoint loads into the same one.
  Td3Agent(const AgentSpec& spec, const Td3Options& options, const std::string& algorithm);

  // a = clip(tanh(μ(s)) + σ ε, -1, 1) · action_scale with ε ~ N(0, I); without noise when
  // deterministic.
  void act(const float* observation, bool deterministic, float* action) override;
  // Stats: critic_loss and q (mean Q1 on the replayed actions, before the critic step) at every
  // update; actor_loss at the delayed actor updates only.
  UpdateStats update() override;
  std::vector<std::string> stat_names() const override {
    return {"critic_loss", "actor_loss", "q"};
  }
  void export_policy(const std::string& path) const override;

  // The pieces of update() on a given batch and N(0, 1) smoothing noise [B, A]:
  // y = r̃ + γ (1 - d) min_j Q̄_j(s', ā') with ā' = clip(μ̄(s') + clip(σ̃ ε, ±c), ±1), no graph;
  torch::Tensor critic_target(const ReplayBatch& batch, const torch::Tensor& noise);
  // Σ_j mean((Q_j(s, a) - y)²) over the critics trained, with Q1(s, a) [B];
  struct CriticLoss {
    torch::Tensor loss, q1;
  };
  CriticLoss critic_loss(const ReplayBatch& batch, const torch::Tensor& target);
  // -mean Q1(s, μ(s)).
  torch::Tensor actor_loss(const ReplayBatch& batch);

  const Td3Options& td3_options() const { return td3_; }
  Mlp& actor() { return actor_; }
  TwinQCritic& critic() { return critic_; }

 private:
  // μ(s) = tanh(network(s)), in [-1, 1]^A.
  static torch::Tensor deterministic_action(Mlp& network, const torch::Tensor& observation);

  Td3Options td3_;
  Mlp actor_, target_actor_;
  TwinQCritic critic_, target_critic_;
  torch::optim::Adam actor_optimizer_, critic_optimizer_;
  CheckpointCounter updates_;
};

}  // namespace guidedrl
