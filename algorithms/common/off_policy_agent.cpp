#include "algorithms/common/off_policy_agent.h"

#include <algorithm>

#include "algorithms/common/agent_archive.h"

namespace guidedrl {

OffPolicyAgent::OffPolicyAgent(const AgentSpec& spec, const OffPolicyOptions& options,
                               std::string algorithm)
    : spec_(spec),
      options_(options),
      exploration_generator_(agent_generator(spec.seed, "exploration")),
      learning_generator_(agent_generator(spec.seed, "learning")),
      replay_(options.replay_capacity, spec.observation_dim, spec.action_dim, options.batch_size),
      algorithm_(std::move(algorithm)),
      stored_action_(spec.action_dim),
      normalised_observation_(spec.observation_dim) {
  if (options.normalize_observations) {
    normalizer_.emplace(spec.observation_dim);
    checkpoint_part("observation_normalizer", *normalizer_);
  }
  if (options.n_step > 1) {
    n_step_.emplace(options.n_step, options.gamma);
    checkpoint_part("n_step_buffer", *n_step_);
  }
}

const float* OffPolicyAgent::normalised_action(const float* action) {
  // A supervisor's action may lie outside the actor's range.
  for (int j = 0; j < spec_.action_dim; ++j) {
    stored_action_[j] =
        std::clamp(static_cast<float>(action[j] / options_.action_scale), -1.0f, 1.0f);
  }
  return stored_action_.data();
}

void OffPolicyAgent::observe(const Transition& t) {
  ++observed_steps_;
  if (normalizer_) normalizer_->add(t.observation);
  const bool done = t.terminated || (t.truncated && options_.terminal_at_time_limit);
  const float* action = normalised_action(t.action);
  if (!n_step_) {
    replay_.add(t.observation, action, t.reward, t.cost, t.next_observation, done ? 1.0f : 0.0f);
    return;
  }
  const size_t o = static_cast<size_t>(spec_.observation_dim);
  n_step_->add({{t.observation, t.observation + o},
                {action, action + spec_.action_dim},
                {t.next_observation, t.next_observation + o},
                t.reward,
                t.cost,
                done,
                t.terminated || t.truncated},
               [this](const float* s, const float* a, double r, double c, const float* next,
                      float d) { replay_.add(s, a, r, c, next, d); });
}

const float* OffPolicyAgent::network_observation(const float* observation) {
  if (!normalizer_) return observation;
  normalizer_->normalise(observation, normalised_observation_.data());
  return normalised_observation_.data();
}

std::optional<InputStandardization> OffPolicyAgent::export_standardization() const {
  if (!normalizer_) return std::nullopt;
  return normalizer_->standardization();
}

double OffPolicyAgent::learning_rate_factor() const {
  if (options_.lr_decay_steps == 0) return 1.0;
  return std::max(0.0, 1.0 - static_cast<double>(observed_steps_) / options_.lr_decay_steps);
}

const ReplayBatch& OffPolicyAgent::sample_batch() {
  const ReplayBatch& raw = replay_.sample(learning_generator_, options_.replay_with_replacement);
  if (!normalizer_) return raw;
  normalised_batch_ = raw;
  normalised_batch_.observation = normalizer_->normalise(raw.observation);
  normalised_batch_.next_observation = normalizer_->normalise(raw.next_observation);
  return normalised_batch_;
}

void OffPolicyAgent::draw_noise(torch::Tensor& noise) {
  noise.normal_(0.0, 1.0, learning_generator_);
}

void OffPolicyAgent::save(const std::string& directory) const {
  torch::serialize::OutputArchive archive = AgentArchive::start(algorithm_, spec_);
  archive.write("observed_steps", torch::tensor({observed_steps_}));
  archive.write("exploration_rng", exploration_generator_.get_state());
  archive.write("learning_rng", learning_generator_.get_state());
  for (const CheckpointPart& part : top_parts_) part.write(archive);
  write_part(archive, "replay", replay_);
  torch::serialize::OutputArchive state;
  for (const CheckpointPart& part : algorithm_parts_) part.write(state);
  archive.write(algorithm_, state);
  AgentArchive::save(archive, directory);
}

void OffPolicyAgent::load(const std::string& directory) {
  torch::serialize::InputArchive archive = AgentArchive::load(directory, algorithm_, spec_);
  torch::Tensor steps, exploration, learning;
  archive.read("observed_steps", steps);
  observed_steps_ = steps[0].item<int64_t>();
  archive.read("exploration_rng", exploration);
  archive.read("learning_rng", learning);
  exploration_generator_.set_state(exploration);
  learning_generator_.set_state(learning);
  for (const CheckpointPart& part : top_parts_) part.read(archive);
  torch::serialize::InputArchive replay, state;
  archive.read("replay", replay);
  replay_.load(replay, directory + "/agent.pt");
  archive.read(algorithm_, state);
  for (const CheckpointPart& part : algorithm_parts_) part.read(state);
}

}  // namespace guidedrl
