#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/agent.h"
#include "core/config.h"
#include "policies/networks/mlp.h"
#include "policies/networks/squashed_gaussian_actor.h"

namespace guidedrl {

// Settings every off-policy actor-critic here shares (keys of the `agent` block). The defaults
// below are SAC v2's; LAC and TD3 replace some by their own.
struct OffPolicyOptions {
  double action_scale = 1.0;  // act() returns tanh(u) · action_scale (the RL part's range)
  double gamma = 0.99;
  double tau = 0.005;  // Polyak weight of the target networks
  int64_t batch_size = 256;
  int64_t replay_capacity = 1'000'000;
  bool replay_with_replacement = true;
  // done = terminated || (truncated && terminal_at_time_limit): whether the last step of an
  // episode cut by the time limit is stored as terminal (no bootstrap).
  bool terminal_at_time_limit = false;
  double lr_actor = 3e-4;  // also the rate of the entropy weight (and of LAC's λ)
  double lr_critic = 3e-4;
  // Every learning rate decays linearly to 0 over this many observed env steps (0 = constant).
  int64_t lr_decay_steps = 0;
  Initialization init = Initialization::kTorchDefault;
  MlpOptions critic = {{256, 256}, Activation::kRelu};
  // Multiplies the cost (LAC) or reward (SAC, TD3) in the losses; the replay buffer and every
  // episode metric keep the environment's units.
  double cost_scale = 1.0;
  // "running" (true): the networks see observations standardised by their running statistics
  // (ObservationNormalizer); "none" (false): raw ones.
  bool normalize_observations = false;
  // Steps summed into one replay transition (NStepBuffer); 1: one-step targets.
  int n_step = 1;

  // Reads the shared keys of an agent block for an agent of `spec`, falling back to `defaults`.
  static OffPolicyOptions from_config(ConfigReader& block, const OffPolicyOptions& defaults,
                                      const AgentSpec& spec);
  // The shared keys set to something the fused updates do not implement.
  std::vector<std::string> unfused_keys() const;
};

// What a maximum-entropy actor-critic (LAC, SAC) adds: a squashed Gaussian actor and its entropy
// weight β_H. The defaults are SAC v2's.
struct MaxEntropyOptions : OffPolicyOptions {
  SquashedGaussianOptions actor = {{{256, 256}, Activation::kRelu}, -20.0, 2.0};
  double entropy_weight = 1.0;  // initial β_H
  bool learn_entropy_weight = true;
  double target_entropy = -1.0;  // H̄; the default is -action_dim

  // OffPolicyOptions::from_config, then `actor`, `entropy_weight`, `learn_entropy_weight` and
  // `target_entropy` (whose default is -action_dim whatever `defaults` holds).
  static MaxEntropyOptions from_config(ConfigReader& block, const MaxEntropyOptions& defaults,
                                       const AgentSpec& spec);
};

}  // namespace guidedrl
