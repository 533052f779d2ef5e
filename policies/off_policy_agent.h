#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/agent.h"
#include "core/replay_buffer.h"
#include "policies/checkpoint_parts.h"
#include "policies/networks/single_observation_actor.h"
#include "policies/networks/squashed_gaussian_actor.h"
#include "policies/off_policy_options.h"
#include "policies/optim/dual_variable.h"

namespace guidedrl {

// What LAC and SAC share, whichever update trains them: a squashed Gaussian actor, a learned
// entropy weight, the replay buffer, private random streams, act()/observe(), checkpoints and
// export. A derived update adds its critics and every optimiser (FlatAdam for the fused updates,
// torch::optim::Adam for the autograd ones), implements update() and registers its parts of the
// checkpoint.
class OffPolicyAgent : public Agent {
 public:
  // `algorithm` names the checkpoint's algorithm ("lac", "sac"): a checkpoint loads only into an
  // agent of the same one.
  OffPolicyAgent(const AgentSpec& spec, const OffPolicyOptions& options, std::string algorithm);

  void act(const float* observation, bool deterministic, float* action) override;
  void observe(const Transition& transition) override;
  int64_t stored_transitions() const override { return replay_.size(); }
  int64_t minimum_transitions() const override {
    return options_.replay_with_replacement ? 1 : options_.batch_size;
  }
  void save(const std::string& directory) const override;
  void load(const std::string& directory) override;
  void export_policy(const std::string& path) const override;

  // LAC's and SAC's update stats as progress.csv reports them (SAC leaves the LAC-only ones
  // empty).
  std::vector<std::string> stat_names() const override;

  const OffPolicyOptions& options() const { return options_; }
  SquashedGaussianActor& actor() { return actor_; }
  ReplayBuffer& replay() { return replay_; }
  double entropy_weight() const { return entropy_weight_.value(); }

 protected:
  // The checkpoint's parts beyond the shared ones, each a member of the derived class: the actor's
  // optimiser (saved as "actor_optimizer"; it belongs to the update: FlatAdam or
  // torch::optim::Adam), and the algorithm's own parts (critics, targets, their optimisers, extra
  // scalars), saved in the algorithm's section in the order added.
  template <class Optimizer>
  void checkpoint_actor_optimizer(Optimizer& optimizer) {
    actor_optimizer_part_ = CheckpointPart::of("actor_optimizer", optimizer);
  }
  template <class Part>
  void checkpoint_algorithm_part(const std::string& key, Part& part) {
    algorithm_parts_.push_back(CheckpointPart::of(key, part));
  }

  // The learning-rate factor of this update, 1 - observed steps / lr_decay_steps (1 without
  // decay); sets the entropy weight's rate, and the update applies it to its optimisers.
  double learning_rate_decay();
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
  DualVariable entropy_weight_;
  ReplayBuffer replay_;
  int64_t observed_steps_ = 0;  // every transition observed: the global step of the lr decay

 private:
  std::string algorithm_;
  CheckpointPart actor_optimizer_part_;
  std::vector<CheckpointPart> algorithm_parts_;
  SingleObservationActor single_actor_;
  std::vector<float> mean_, log_std_, stored_action_;
};

// A private generator for one named random stream of an agent ("actor_init", "exploration", ...).
torch::Generator agent_generator(uint64_t seed, std::string_view stream);

}  // namespace guidedrl
