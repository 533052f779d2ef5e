#include "policies/off_policy_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/DistributionsHelper.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "core/error.h"
#include "core/files.h"
#include "core/seeding.h"
#include "policies/networks/actor_export.h"

namespace guidedrl {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCheckpointFile = "agent.pt";

}  // namespace

torch::Generator agent_generator(uint64_t seed, std::string_view stream) {
  return at::make_generator<at::CPUGeneratorImpl>(derive_seed(seed, stream));
}

OffPolicyAgent::OffPolicyAgent(const AgentSpec& spec, const OffPolicyOptions& options,
                               std::string algorithm)
    : spec_(spec),
      options_(options),
      exploration_generator_(agent_generator(spec.seed, "exploration")),
      learning_generator_(agent_generator(spec.seed, "learning")),
      actor_(spec.observation_dim, spec.action_dim, options.actor),
      entropy_weight_(options.entropy_weight, options.lr_actor),
      replay_(options.replay_capacity, spec.observation_dim, spec.action_dim, options.batch_size),
      algorithm_(std::move(algorithm)),
      single_actor_(*actor_),
      mean_(spec.action_dim),
      log_std_(spec.action_dim),
      stored_action_(spec.action_dim) {
  torch::Generator init = agent_generator(spec.seed, "actor_init");
  actor_->network()->initialize(options.init, init);
}

void OffPolicyAgent::act(const float* observation, bool deterministic, float* action) {
  single_actor_.heads(observation, mean_.data(), log_std_.data());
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

void OffPolicyAgent::observe(const Transition& t) {
  // Replay holds the actor's own scale; a supervisor's action may lie outside it.
  for (int j = 0; j < spec_.action_dim; ++j) {
    stored_action_[j] =
        std::clamp(static_cast<float>(t.action[j] / options_.action_scale), -1.0f, 1.0f);
  }
  const bool done = t.terminated || (t.truncated && options_.terminal_at_time_limit);
  replay_.add(t.observation, stored_action_.data(), t.reward, t.cost, t.next_observation, done);
  ++observed_steps_;
}

std::vector<std::string> OffPolicyAgent::stat_names() const {
  return {"critic_loss", "actor_loss", "lambda", "entropy_weight", "entropy", "lyapunov_decrease"};
}

double OffPolicyAgent::learning_rate_decay() {
  if (options_.lr_decay_steps == 0) return 1.0;
  const double factor =
      std::max(0.0, 1.0 - static_cast<double>(observed_steps_) / options_.lr_decay_steps);
  entropy_weight_.set_learning_rate(options_.lr_actor * factor);
  return factor;
}

const ReplayBatch& OffPolicyAgent::sample_batch() {
  return replay_.sample(learning_generator_, options_.replay_with_replacement);
}

void OffPolicyAgent::draw_noise(torch::Tensor& noise) {
  noise.normal_(0.0, 1.0, learning_generator_);
}

double OffPolicyAgent::update_entropy_weight(double mean_log_prob) {
  if (!options_.learn_entropy_weight) return 0.0;
  return entropy_weight_.update(mean_log_prob + options_.target_entropy);
}

void OffPolicyAgent::save(const std::string& directory) const {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error)
    throw InputError(directory + ": cannot create checkpoint directory: " + error.message());
  torch::serialize::OutputArchive archive;
  archive.write("algorithm", c10::IValue(algorithm_));
  archive.write("dims", torch::tensor({static_cast<int64_t>(spec_.observation_dim),
                                       static_cast<int64_t>(spec_.action_dim)}));
  archive.write("observed_steps", torch::tensor({observed_steps_}));
  archive.write("exploration_rng", exploration_generator_.get_state());
  archive.write("learning_rng", learning_generator_.get_state());
  write_part(archive, "actor", *actor_);
  actor_optimizer_part_.write(archive);
  write_part(archive, "entropy_weight", entropy_weight_);
  write_part(archive, "replay", replay_);
  torch::serialize::OutputArchive state;
  for (const CheckpointPart& part : algorithm_parts_) part.write(state);
  archive.write(algorithm_, state);
  // Written beside, then renamed: an interrupted save leaves the previous checkpoint intact.
  write_atomic((fs::path(directory) / kCheckpointFile).string(),
               [&](const std::string& temporary) { archive.save_to(temporary); });
}

void OffPolicyAgent::load(const std::string& directory) {
  const std::string path = (fs::path(directory) / kCheckpointFile).string();
  if (!fs::exists(path)) {
    throw InputError(directory + ": not an agent checkpoint (" + kCheckpointFile + " not found)");
  }
  torch::serialize::InputArchive archive;
  archive.load_from(path);
  c10::IValue name;
  archive.read("algorithm", name);
  if (name.toStringRef() != algorithm_) {
    throw InputError(fmt::format("{}: checkpoint of a \"{}\" agent; this agent is \"{}\"", path,
                                 name.toStringRef(), algorithm_));
  }
  torch::Tensor dims, steps, exploration, learning;
  archive.read("dims", dims);
  if (dims[0].item<int64_t>() != spec_.observation_dim ||
      dims[1].item<int64_t>() != spec_.action_dim) {
    throw InputError(fmt::format(
        "{}: checkpoint for observation_dim {} and action_dim {}; this agent has {} and {}", path,
        dims[0].item<int64_t>(), dims[1].item<int64_t>(), spec_.observation_dim, spec_.action_dim));
  }
  archive.read("observed_steps", steps);
  observed_steps_ = steps[0].item<int64_t>();
  archive.read("exploration_rng", exploration);
  archive.read("learning_rng", learning);
  exploration_generator_.set_state(exploration);
  learning_generator_.set_state(learning);
  read_part(archive, "actor", *actor_);
  read_part(archive, "entropy_weight", entropy_weight_);
  actor_optimizer_part_.read(archive);
  torch::serialize::InputArchive replay, state;
  archive.read("replay", replay);
  replay_.load(replay, path);
  archive.read(algorithm_, state);
  for (const CheckpointPart& part : algorithm_parts_) part.read(state);
}

void OffPolicyAgent::export_policy(const std::string& path) const {
  export_deterministic_actor(*actor_, options_.action_scale, path);
}

}  // namespace guidedrl
