#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/agent.h"
#include "core/replay_buffer.h"
#include "policies/dual_variable.h"
#include "policies/flat_adam.h"
#include "policies/networks/single_observation_actor.h"
#include "policies/networks/squashed_gaussian_actor.h"
#include "policies/off_policy_options.h"

namespace guidedrl {

// What LAC and SAC share: a squashed Gaussian actor with its optimiser, a learned entropy weight,
// the replay buffer, private random streams, act()/observe(), checkpoints and export. A derived
// algorithm adds its critics and implements update() and its part of the checkpoint.
class OffPolicyAgent : public Agent {
 public:
  OffPolicyAgent(const AgentSpec& spec, const OffPolicyOptions& options);

  void act(const float* observation, bool deterministic, float* action) override;
  void observe(const Transition& transition) override;
  int64_t stored_transitions() const override { return replay_.size(); }
  int64_t minimum_transitions() const override {
    return options_.replay_with_replacement ? 1 : options_.batch_size;
  }
  void save(const std::string& directory) const override;
  void load(const std::string& directory) override;
  void export_policy(const std::string& path) const override;

  // Floating-point operations of one update(), counted from the layer sizes (for benchmarks).
  virtual double update_flops() const = 0;

  const OffPolicyOptions& options() const { return options_; }
  SquashedGaussianActor& actor() { return actor_; }
  ReplayBuffer& replay() { return replay_; }
  double entropy_weight() const { return entropy_weight_.value(); }

 protected:
  // The checkpoint's algorithm name and its algorithm-specific part (critics, targets, their
  // optimisers, extra scalars).
  virtual std::string algorithm() const = 0;
  virtual void save_state(torch::serialize::OutputArchive& archive) const = 0;
  virtual void load_state(torch::serialize::InputArchive& archive) = 0;

  // Sets the decayed learning rates of this update (actor, entropy weight, critic) and returns
  // the decay factor, for any further optimiser of the derived class.
  double apply_learning_rate_decay(FlatAdam& critic_optimizer);
  // A batch from the replay buffer (overwritten by the next one).
  const ReplayBatch& sample_batch();
  // Fills `noise` with N(0, 1) draws from the learning stream.
  void draw_noise(torch::Tensor& noise);
  // Steps the entropy weight on sg(mean log π) + H̄ when it is learned; returns its loss.
  double update_entropy_weight(double mean_log_prob);

  AgentSpec spec_;
  OffPolicyOptions options_;
  // Separate streams, so that exploration does not shift with the batch size and vice versa.
  torch::Generator exploration_generator_;
  torch::Generator learning_generator_;
  SquashedGaussianActor actor_;
  FlatAdam actor_optimizer_;
  DualVariable entropy_weight_;
  ReplayBuffer replay_;
  int64_t observed_steps_ = 0;  // every transition observed: the global step of the lr decay

 private:
  SingleObservationActor single_actor_;
  std::vector<float> mean_, log_std_, stored_action_;
};

// A private generator for one named random stream of an agent ("actor_init", "exploration", ...).
torch::Generator agent_generator(uint64_t seed, std::string_view stream);

}  // namespace guidedrl
