#include "algorithms/common/max_entropy_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/DistributionsHelper.h>

#include <cmath>
#include <mutex>

#include "policies/networks/actor_export.h"

namespace guidedrl {

MaxEntropyAgent::MaxEntropyAgent(const AgentSpec& spec, const MaxEntropyOptions& options,
                                 std::string algorithm)
    : OffPolicyAgent(spec, options, std::move(algorithm)),
      max_entropy_(options),
      actor_(spec.observation_dim, spec.action_dim, options.actor),
      entropy_weight_(options.entropy_weight, options.lr_actor),
      single_actor_(*actor_),
      mean_(spec.action_dim),
      log_std_(spec.action_dim) {
  torch::Generator init = agent_generator(spec.seed, "actor_init");
  actor_->network()->initialize(options.init, init);
  // The order of the checkpoint's top parts: actor, actor_optimizer (added by the update),
  // entropy_weight; parts are keyed, so the order only fixes the file's layout.
  checkpoint_part("actor", *actor_);
  checkpoint_part("entropy_weight", entropy_weight_);
}

void MaxEntropyAgent::act(const float* observation, bool deterministic, float* action) {
  single_actor_.heads(network_observation(observation), mean_.data(), log_std_.data());
  const double scale = options_.action_scale;
  if (deterministic) {
    for (int j = 0; j < spec_.action_dim; ++j) action[j] = scale * std::tanh(mean_[j]);
    return;
  }
  auto* engine = at::check_generator<at::CPUGeneratorImpl>(exploration_generator_);
  std::lock_guard<std::mutex> lock(exploration_generator_.mutex());
  at::normal_distribution<double> normal(0.0, 1.0);
  for (int j = 0; j < spec_.action_dim; ++j) {
    const double u = mean_[j] + std::exp(static_cast<double>(log_std_[j])) * normal(engine);
    action[j] = static_cast<float>(scale * std::tanh(u));
  }
}

std::vector<std::string> MaxEntropyAgent::stat_names() const {
  return {"critic_loss", "actor_loss", "lambda", "entropy_weight", "entropy", "lyapunov_decrease"};
}

double MaxEntropyAgent::learning_rate_decay() {
  const double factor = learning_rate_factor();
  entropy_weight_.set_learning_rate(options_.lr_actor * factor);
  return factor;
}

double MaxEntropyAgent::update_entropy_weight(double mean_log_prob) {
  if (!max_entropy_.learn_entropy_weight) return 0.0;
  return entropy_weight_.update(mean_log_prob + max_entropy_.target_entropy);
}

void MaxEntropyAgent::export_policy(const std::string& path) const {
  export_deterministic_actor(*actor_, options_.action_scale, path, export_standardization());
}

}  // namespace guidedrl
