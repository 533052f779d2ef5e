#pragma once

#include <string>
#include <vector>

#include "algorithms/common/max_entropy_agent.h"
#include "algorithms/common/off_policy_options.h"
#include "core/config.h"
#include "policies/networks/lyapunov_critic.h"
#include "policies/networks/squashed_gaussian_actor.h"
#include "policies/optim/dual_variable.h"

namespace guidedrl {

// Where the critic target's next action a'' comes from (agent.target_action).
enum class TargetAction { kTargetActor, kActor };

// LAC (Han et al. 2020) as algorithms.md describes it, registered as "lac". The keys after
// `lambda` are ablation switches; their defaults are the paper's LAC.
struct LacOptions {
  MaxEntropyOptions common = defaults();
  double alpha3 = 0.995;  // weight of the cost in the Lyapunov decrease (released code)
  double lambda = 1.0;    // initial multiplier λ, clipped to [0, 1]
  LyapunovOutput lyapunov_output = LyapunovOutput::kSumOfSquares;
  bool actor_entropy = true;  // the actor loss's β_H log π term; false: β_H unused and not learned
  bool learn_lambda = true;  // false: λ stays at `lambda`
  TargetAction target_action = TargetAction::kTargetActor;

  // The paper's values, with its released code's where the two differ (paper-method §6).
  static MaxEntropyOptions defaults();
  static LacOptions from_config(ConfigReader& block, const AgentSpec& spec);
  // The keys set to something the fused update (LacAgent) does not implement.
  std::vector<std::string> unfused_keys() const;
};

// What both LAC updates (LacAutogradAgent, LacAgent) share beyond MaxEntropyAgent: the Lyapunov
// critic, its target, the target actor and the multiplier λ, initialised and checkpointed alike.
// The update adds its optimisers.
class LacBase : public MaxEntropyAgent {
 public:
  LacBase(const AgentSpec& spec, const LacOptions& options);

  const LacOptions& lac_options() const { return lac_; }
  double lambda() const { return lambda_.value(); }
  LyapunovCritic& critic() { return critic_; }
  LyapunovCritic& target_critic() { return target_critic_; }
  SquashedGaussianActor& target_actor() { return target_actor_; }

 protected:
  LacOptions lac_;
  LyapunovCritic critic_, target_critic_;
  SquashedGaussianActor target_actor_;
  DualVariable lambda_;
};

}  // namespace guidedrl
