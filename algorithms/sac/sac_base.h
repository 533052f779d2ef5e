#pragma once

#include <string>
#include <vector>

#include "algorithms/common/max_entropy_agent.h"
#include "algorithms/common/off_policy_options.h"
#include "core/config.h"
#include "policies/networks/twin_q_critic.h"

namespace guidedrl {

// SAC v2 with automatic entropy tuning (Haarnoja et al. 2018), registered as "sac".
// SAC v2's defaults are MaxEntropyOptions' own: lr 3e-4, γ 0.99, batch 256, 2 × 256 ReLU,
// τ 0.005, log-std in [-20, 2], bootstrap on truncation.
struct SacOptions {
  MaxEntropyOptions common;
  bool twin_critics = true;  // clipped double Q; false: one Q network, no min

  // The keys set to something the fused update (SacAgent) does not implement.
  std::vector<std::string> unfused_keys() const;
  static SacOptions from_config(ConfigReader& block, const AgentSpec& spec);
};

// What both SAC updates (SacAutogradAgent, SacAgent) share beyond MaxEntropyAgent: the twin Q
// critics and their target, initialised and checkpointed alike. The update adds its optimisers.
class SacBase : public MaxEntropyAgent {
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
