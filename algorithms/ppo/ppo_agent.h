#pragma once

#include <torch/torch.h>

#include <optional>
#include <string>
#include <vector>

#include "algorithms/common/checkpoint_parts.h"
#include "algorithms/common/observation_normalizer.h"
#include "algorithms/ppo/rollout.h"
#include "core/agent.h"
#include "core/config.h"
#include "policies/networks/mlp.h"

namespace guidedrl {

// PPO with the clipped surrogate (Schulman et al. 2017) and GAE(λ), registered as "ppo"; the
// defaults are Stable-Baselines3's and CleanRL's ppo_continuous_action (2 × 64 tanh networks,
// orthogonal initialisation, state-independent log-std, one Adam with ε = 1e-5).
struct PpoOptions {
  double action_scale = 1.0;  // act() returns tanh(u) · action_scale
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double learning_rate = 3e-4;
  int64_t rollout_steps = 2048;  // transitions per update cycle
  int epochs = 10;               // passes over each rollout
  int64_t minibatch_size = 64;
  double clip_range = 0.2;
  double value_coef = 0.5;
  double entropy_coef = 0.0;
  double max_grad_norm = 0.5;
  double log_std_init = 0.0;
  double cost_scale = 1.0;  // multiplies the reward in the losses
  // "running" (true): observations standardised by their running statistics, as each arrives
  // (the rollout keeps them as the policy saw them); "none" (false).
  bool normalize_observations = false;
  Initialization init = Initialization::kOrthogonal;
  MlpOptions actor = {{64, 64}, Activation::kTanh};
  MlpOptions critic = {{64, 64}, Activation::kTanh};

  static PpoOptions from_config(ConfigReader& block, const AgentSpec& spec);
  int64_t minibatches_per_epoch() const {
    return (rollout_steps + minibatch_size - 1) / minibatch_size;
  }
};

// On-policy: observe() fills the rollout; once it holds rollout_steps transitions, updates_due()
// asks for epochs × ⌈rollout_steps / minibatch_size⌉ updates, each one minibatch gradient step,
// and the last of them empties the rollout. The actor is a Gaussian on u squashed to
// a = tanh(u) · action_scale. A step the safety supervisor took is not the agent's action: it
// stays in the rollout for the values and the advantages (its reward and its next state are
// real), but not in the policy loss.
class PpoAgent : public Agent {
 public:
  PpoAgent(const AgentSpec& spec, const PpoOptions& options);

  void act(const float* observation, bool deterministic, float* action) override;
  void observe(const Transition& transition) override;
  int64_t stored_transitions() const override { return rollout_.size(); }
  int updates_due(const UpdateSchedule& schedule) const override;
  // Stats: policy_loss, value_loss, entropy (of the Gaussian on u), approx_kl
  // (mean (r - 1) - log r) and clip_fraction.
  UpdateStats update() override;
  std::vector<std::string> stat_names() const override {
    return {"policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction"};
  }

  void save(const std::string& directory) const override;
  void load(const std::string& directory) override;
  void export_policy(const std::string& path) const override;

  // The loss of one minibatch of the prepared rollout, with its stats (for tests).
  struct Loss {
    torch::Tensor total, policy, value, entropy, approx_kl, clip_fraction;
  };
  Loss loss(const torch::Tensor& indices);
  // V(s) of the rollout's states under the current critic (GAE's baseline).
  torch::Tensor value(const torch::Tensor& observation);

  Mlp& actor() { return actor_; }  // the mean of u
  Mlp& critic() { return critic_; }
  const torch::Tensor& log_std() const { return log_std_; }

 private:
  // The update cycle's data: the rollout's first rollout_steps transitions, their advantages and
  // value targets, and every epoch's minibatch order.
  struct Cycle {
    Rollout::Batch batch;
    torch::Tensor advantage, value_target, order;
  };
  void start_cycle();
  // The observation as the networks see it (into `out`, or `observation` itself).
  const float* network_observation(const float* observation, std::vector<float>& out) const;
  torch::Tensor log_prob(const torch::Tensor& observation, const torch::Tensor& u);

  AgentSpec spec_;
  PpoOptions options_;
  torch::Generator exploration_generator_, learning_generator_;
  Mlp actor_, critic_;
  torch::Tensor log_std_;                  // [A], learned, independent of the state
  std::vector<torch::Tensor> parameters_;  // actor's, critic's and log_std_: what Adam steps
  torch::optim::Adam optimizer_;
  Rollout rollout_;
  std::optional<ObservationNormalizer> normalizer_;
  std::vector<float> normalised_, normalised_next_;
  CheckpointCounter cycle_updates_;  // updates done in the current cycle
  std::optional<Cycle> cycle_;       // prepared at the cycle's first update
};

}  // namespace guidedrl
