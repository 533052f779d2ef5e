#pragma once

#include <string>
#include <vector>

#include "algorithms/common/off_policy_agent.h"
#include "algorithms/common/off_policy_options.h"
#include "policies/networks/single_observation_actor.h"
#include "policies/networks/squashed_gaussian_actor.h"
#include "policies/optim/dual_variable.h"

namespace guidedrl {

// What LAC and SAC share beyond OffPolicyAgent, whichever update trains them: a squashed Gaussian
// actor, a learned entropy weight β_H, act() and export. A derived update adds its critics and
// every optimiser (FlatAdam for the fused updates, torch::optim::Adam for the autograd ones),
// implements update() and registers its parts of the checkpoint.
class MaxEntropyAgent : public OffPolicyAgent {
 public:
  MaxEntropyAgent(const AgentSpec& spec, const MaxEntropyOptions& options, std::string algorithm);

  void act(const float* observation, bool deterministic, float* action) override;
  void export_policy(const std::string& path) const override;
  // LAC's and SAC's update stats as progress.csv reports them (SAC leaves the LAC-only ones
  // empty).
  std::vector<std::string> stat_names() const override;

  const MaxEntropyOptions& max_entropy_options() const { return max_entropy_; }
  SquashedGaussianActor& actor() { return actor_; }
  double entropy_weight() const { return entropy_weight_.value(); }

 protected:
  // The actor's optimiser, saved as "actor_optimizer" (FlatAdam or torch::optim::Adam).
  template <class Optimizer>
  void checkpoint_actor_optimizer(Optimizer& optimizer) {
    checkpoint_part("actor_optimizer", optimizer);
  }
  // learning_rate_factor(), applied to the entropy weight's rate too.
  double learning_rate_decay();
  // Steps the entropy weight on sg(mean log π) + H̄ when it is learned; returns its loss.
  double update_entropy_weight(double mean_log_prob);

  MaxEntropyOptions max_entropy_;
  SquashedGaussianActor actor_;
  DualVariable entropy_weight_;

 private:
  SingleObservationActor single_actor_;
  std::vector<float> mean_, log_std_;
};

}  // namespace guidedrl
