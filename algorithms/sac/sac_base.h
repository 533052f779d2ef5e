#pragma once

#include <string>
#include <vector>

#include "core/config.h"
#include "policies/networks/twin_q_critic.h"
#include "policies/off_policy_agent.h"
#include "policies/off_policy_options.h"

namespace guidedrl {

// SAC v2 with automatic entropy tuning (Haarnoja et al. 2018), registered as "sac".
// SAC v2's defaults are OffPolicyOptions' own: lr 3e-4, γ 0.99, batch 256, 2 × 256 ReLU,
// τ 0.005, log-std in [-20, 2], bootstrap on truncation.
struct SacOptions {
  OffPolicyOptions common;
  bool twin_critics = true;  // clipped double Q; false: one Q network, no min

  // The keys set to something the fused update (SacAgent) does not implement.
  std::vector<std::string> unfused_keys() const;
  static SacOptions from_config(ConfigReader& block, const AgentSpec& spec);
};

// What both SAC updates (SacAutogradAgent, SacAgent) share beyond OffPolicyAgent: the twin Q
// critics and their target, initialised and checkpointed alike. The update adds its optimisers.
class SacBase : public OffPolicyAgent {
 public:
  SacBase(const AgentSpec& spec, const SacOptions& options);

  // Q1 and Q2 (Q1 alone is trained without twin_critics), and their Polyak average.
  TwinQCritic& critic() { return critic_; }
  TwinQCritic& target_critic() { return target_critic_; }

 protected:
  SacOptions sac_;
  TwinQCritic critic_;
  TwinQCritic target_critic_;
};

}  // namespace guidedrl
