#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/common/agent_generator.h"
#include "algorithms/common/checkpoint_parts.h"
#include "algorithms/common/n_step_buffer.h"
#include "algorithms/common/observation_normalizer.h"
#include "algorithms/common/off_policy_options.h"
#include "core/agent.h"
#include "core/replay_buffer.h"
#include "policies/networks/actor_export.h"

namespace guidedrl {

// What every off-policy learner here shares, whatever its actor: the replay buffer, private random
// streams, observe() (with n-step transitions and the observation statistics), the learning-rate
// decay and checkpoints. A derived agent adds its actor,
// critics and optimisers, implements act(), update() and export_policy(), and registers each of
// its members as a part of the checkpoint.
class OffPolicyAgent : public Agent {
 public:
  // `algorithm` names the checkpoint's algorithm ("lac", "td3", ...): a checkpoint loads only into
  // an agent of the same one.
  OffPolicyAgent(const AgentSpec& spec, const OffPolicyOptions& options, std::string algorithm);

  void observe(const Transition& transition) override;
  int64_t stored_transitions() const override { return replay_.size(); }
  int64_t minimum_transitions() const override {
    return options_.replay_with_replacement ? 1 : options_.batch_size;
  }
  void save(const std::string& directory) const override;
  void load(const std::string& directory) override;

  const OffPolicyOptions& options() const { return options_; }
  ReplayBuffer& replay() { return replay_; }

 protected:
  // Parts of the checkpoint, each a member of the derived class that outlives the agent's use of
  // it: the actor's ("actor", "actor_optimizer", ...) at the top of the archive, the algorithm's
  // own (critics, targets, their optimisers, extra scalars) in the algorithm's section, each in
  // the order added.
  template <class Part>
  void checkpoint_part(const std::string& key, Part& part) {
    top_parts_.push_back(CheckpointPart::of(key, part));
  }
  template <class Part>
  void checkpoint_algorithm_part(const std::string& key, Part& part) {
    algorithm_parts_.push_back(CheckpointPart::of(key, part));
  }

  // The learning-rate factor of this update, 1 - observed steps / lr_decay_steps (1 without
  // decay); the update applies it to its optimisers.
  double learning_rate_factor() const;
  // A batch from the replay buffer (overwritten by the next one), its observations normalised
  // with agent.observation_normalization.
  const ReplayBatch& sample_batch();
  // The observation as the networks see it: normalised, or `observation` itself (the buffer is
  // overwritten by the next call).
  const float* network_observation(const float* observation);
  // The normalisation the exported policy applies first (none without it).
  std::optional<InputStandardization> export_standardization() const;
  // Fills `noise` with N(0, 1) draws from the learning stream.
  void draw_noise(torch::Tensor& noise);
  // The action as the replay buffer keeps it: in the actor's own range [-1, 1].
  const float* normalised_action(const float* action);

  AgentSpec spec_;
  OffPolicyOptions options_;
  // Separate streams, so that exploration does not shift with the batch size and vice versa.
  torch::Generator exploration_generator_;
  torch::Generator learning_generator_;
  ReplayBuffer replay_;
  int64_t observed_steps_ = 0;  // every transition observed: the global step of the lr decay

 private:
  std::string algorithm_;
  std::vector<CheckpointPart> top_parts_, algorithm_parts_;
  std::vector<float> stored_action_, normalised_observation_;
  std::optional<ObservationNormalizer> normalizer_;
  std::optional<NStepBuffer> n_step_;
  ReplayBatch normalised_batch_;
};

}  // namespace guidedrl
