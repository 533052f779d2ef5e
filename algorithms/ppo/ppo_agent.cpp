// PPO on autograd, after Schulman et al. (2017) and CleanRL's ppo_continuous_action.
#include "algorithms/ppo/ppo_agent.h"

#include <cmath>

#include "algorithms/common/agent_archive.h"
#include "algorithms/common/agent_backend.h"
#include "algorithms/common/agent_generator.h"
#include "core/registry.h"
#include "policies/networks/actor_export.h"
#include "policies/networks/squashed_gaussian_actor.h"
#include "policies/optim/torch_adam.h"

namespace guidedrl {

namespace {

constexpr const char* kAlgorithm = "ppo";
// The largest |a| / action_scale whose atanh is taken: tanh(u) rounds to ±1 in float beyond it.
constexpr double kMaxSquashed = 1.0 - 1e-6;

}  // namespace

PpoOptions PpoOptions::from_config(ConfigReader& block, const AgentSpec& spec) {
  PpoOptions o;
  o.action_scale = block.number("action_scale", o.action_scale, Range::positive());
  o.gamma = block.number("gamma", o.gamma, Range::closed(0.0, 1.0));
  o.gae_lambda = block.number("gae_lambda", o.gae_lambda, Range::closed(0.0, 1.0));
  o.learning_rate = block.number("learning_rate", o.learning_rate, Range::non_negative());
  o.rollout_steps = block.integer("rollout_steps", o.rollout_steps, Range::closed(1, 1 << 24));
  o.epochs = static_cast<int>(block.integer("epochs", o.epochs, Range::closed(1, 1000)));
  o.minibatch_size = block.integer("minibatch_size", o.minibatch_size, Range::closed(1, 1 << 24));
  if (o.minibatch_size > o.rollout_steps) {
    block.fail("minibatch_size", "a minibatch larger than the rollout; expected <= " +
                                     block.key_path("rollout_steps") + " = " +
                                     std::to_string(o.rollout_steps));
  }
  o.clip_range = block.number("clip_range", o.clip_range, Range::positive());
  o.value_coef = block.number("value_coef", o.value_coef, Range::non_negative());
  o.entropy_coef = block.number("entropy_coef", o.entropy_coef, Range::non_negative());
  o.max_grad_norm = block.number("max_grad_norm", o.max_grad_norm, Range::positive());
  o.log_std_init = block.number("log_std_init", o.log_std_init, Range::closed(-20.0, 2.0));
  o.cost_scale = block.number("cost_scale", o.cost_scale, Range::positive());
  o.normalize_observations =
      block.string("observation_normalization", "none", {"none", "running"}) == "running";
  o.init = read_initialization(block, "init", o.init);
  ConfigReader actor = block.child("actor");
  o.actor = MlpOptions::from_config(actor, o.actor);
  actor.done();
  ConfigReader critic = block.child("critic");
  o.critic = MlpOptions::from_config(critic, o.critic);
  critic.done();
  return o;
}

PpoAgent::PpoAgent(const AgentSpec& spec, const PpoOptions& options)
    : spec_(spec),
      options_(options),
      exploration_generator_(agent_generator(spec.seed, "exploration")),
      learning_generator_(agent_generator(spec.seed, "learning")),
      actor_(spec.observation_dim, options.actor, spec.action_dim),
      critic_(spec.observation_dim, options.critic, 1),
      log_std_(torch::full({spec.action_dim}, options.log_std_init).set_requires_grad(true)),
      parameters_([&] {
        std::vector<torch::Tensor> p = actor_->parameters();
        for (const auto& c : critic_->parameters()) p.push_back(c);
        p.push_back(log_std_);
        return p;
      }()),
      optimizer_(parameters_, torch::optim::AdamOptions(options.learning_rate).eps(1e-5)),
      rollout_(spec.observation_dim, spec.action_dim),
      normalised_(spec.observation_dim),
      normalised_next_(spec.observation_dim) {
  if (options.normalize_observations) normalizer_.emplace(spec.observation_dim);
  torch::Generator actor_init = agent_generator(spec.seed, "actor_init");
  actor_->initialize(options.init, actor_init);
  torch::Generator critic_init = agent_generator(spec.seed, "critic_init");
  critic_->initialize(options.init, critic_init);
}

torch::Tensor PpoAgent::log_prob(const torch::Tensor& observation, const torch::Tensor& u) {
  const torch::Tensor mean = actor_->forward(observation);
  return squashed_gaussian_log_prob(u, mean, log_std_.expand_as(mean));
}

torch::Tensor PpoAgent::value(const torch::Tensor& observation) {
  return critic_->forward(observation).squeeze(-1);
}

const float* PpoAgent::network_observation(const float* observation,
                                           std::vector<float>& out) const {
  if (!normalizer_) return observation;
  normalizer_->normalise(observation, out.data());
  return out.data();
}

void PpoAgent::act(const float* observation, bool deterministic, float* action) {
  torch::NoGradGuard no_grad;
  const torch::Tensor s =
      torch::from_blob(const_cast<float*>(network_observation(observation, normalised_)),
                       {1, spec_.observation_dim});
  torch::Tensor u = actor_->forward(s)[0];
  if (!deterministic) {
    u = u + torch::exp(log_std_) * torch::randn(u.sizes(), exploration_generator_);
  }
  const torch::Tensor a = options_.action_scale * torch::tanh(u);
  std::copy(a.data_ptr<float>(), a.data_ptr<float>() + spec_.action_dim, action);
}

void PpoAgent::observe(const Transition& t) {
  // u = atanh(a / action_scale) recovers the sample from the action applied; log π is taken now,
  // under the policy that acted (the policy changes only when the rollout is full), on the
  // observation as it saw it.
  torch::NoGradGuard no_grad;
  torch::Tensor u = torch::from_blob(const_cast<float*>(t.action), {1, spec_.action_dim})
                        .div(options_.action_scale)
                        .clamp(-kMaxSquashed, kMaxSquashed)
                        .atanh();
  const float* observation = network_observation(t.observation, normalised_);
  const float* next = network_observation(t.next_observation, normalised_next_);
  const torch::Tensor s =
      torch::from_blob(const_cast<float*>(observation), {1, spec_.observation_dim});
  const double lp = log_prob(s, u).item<double>();
  rollout_.add(t, observation, next, u.data_ptr<float>(), lp, options_.cost_scale * t.reward);
  if (normalizer_) normalizer_->add(t.observation);
}

int PpoAgent::updates_due(const UpdateSchedule&) const {
  if (rollout_.size() < options_.rollout_steps) return 0;
  return static_cast<int>(options_.epochs * options_.minibatches_per_epoch() -
                          cycle_updates_.value);
}

void PpoAgent::start_cycle() {
  torch::NoGradGuard no_grad;
  Cycle c;
  c.batch = rollout_.front(options_.rollout_steps);
  const torch::Tensor v = value(c.batch.observation);
  const torch::Tensor next_v = value(c.batch.next_observation);
  c.advantage = generalised_advantages(c.batch.reward, v, next_v, c.batch.terminated,
                                       c.batch.chain_ends, options_.gamma, options_.gae_lambda);
  c.value_target = c.advantage + v;
  std::vector<torch::Tensor> epochs;
  for (int e = 0; e < options_.epochs; ++e) {
    epochs.push_back(torch::randperm(options_.rollout_steps, learning_generator_));
  }
  c.order = torch::stack(epochs);  // [epochs, rollout_steps]
  cycle_ = std::move(c);
}

PpoAgent::Loss PpoAgent::loss(const torch::Tensor& indices) {
  const Cycle& c = *cycle_;
  const torch::Tensor s = c.batch.observation.index_select(0, indices);
  const torch::Tensor u = c.batch.u.index_select(0, indices);
  const torch::Tensor own = c.batch.own_action.index_select(0, indices);
  torch::Tensor advantage = c.advantage.index_select(0, indices);
  // Advantages normalised per minibatch (CleanRL's norm_adv); one sample has no spread.
  if (indices.size(0) > 1) advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8);

  // r_t(θ) = π_θ(u|s) / π_old(u|s); the clipped surrogate, over the agent's own steps only.
  const torch::Tensor log_ratio = log_prob(s, u) - c.batch.log_prob.index_select(0, indices);
  const torch::Tensor ratio = log_ratio.exp();
  const torch::Tensor surrogate =
      torch::max(-advantage * ratio,
                 -advantage * ratio.clamp(1.0 - options_.clip_range, 1.0 + options_.clip_range));
  const torch::Tensor own_count = own.sum().clamp_min(1.0);
  Loss l;
  l.policy = (surrogate * own).sum() / own_count;
  // Value loss 0.5 · mean((V(s) - (A + V_old(s)))²), over every step.
  l.value = 0.5 * (value(s) - c.value_target.index_select(0, indices)).square().mean();
  // Entropy of the Gaussian on u (the squashed one has no closed form), per action dimension
  // summed: Σ_j (log σ_j + ½ log 2πe).
  l.entropy = (log_std_ + 0.5 * std::log(2.0 * M_PI * M_E)).sum();
  l.total = l.policy - options_.entropy_coef * l.entropy + options_.value_coef * l.value;
  {
    torch::NoGradGuard no_grad;
    l.approx_kl = ((ratio - 1.0) - log_ratio).mul(own).sum() / own_count;
    l.clip_fraction =
        ((ratio - 1.0).abs() > options_.clip_range).to(torch::kFloat).mul(own).sum() / own_count;
  }
  return l;
}

UpdateStats PpoAgent::update() {
  if (cycle_updates_.value == 0) start_cycle();
  // 1. This update's minibatch: the next slice of its epoch's permutation.
  const int64_t per_epoch = options_.minibatches_per_epoch();
  const int64_t epoch = cycle_updates_.value / per_epoch;
  const int64_t start = (cycle_updates_.value % per_epoch) * options_.minibatch_size;
  const int64_t size = std::min(options_.minibatch_size, options_.rollout_steps - start);
  const torch::Tensor indices = cycle_->order[epoch].narrow(0, start, size);

  // 2. One Adam step on L = L_clip - c_H H + c_V L_V, the gradient's norm clipped.
  const Loss l = loss(indices);
  optimizer_.zero_grad();
  l.total.backward();
  torch::nn::utils::clip_grad_norm_(parameters_, options_.max_grad_norm);
  optimizer_.step();

  // 3. The cycle's last update drops the rollout it used.
  if (++cycle_updates_.value == options_.epochs * per_epoch) {
    rollout_.drop_front(options_.rollout_steps);
    cycle_updates_.value = 0;
    cycle_.reset();
  }
  return {{"policy_loss", l.policy.item<double>()},
          {"value_loss", l.value.item<double>()},
          {"entropy", l.entropy.item<double>()},
          {"approx_kl", l.approx_kl.item<double>()},
          {"clip_fraction", l.clip_fraction.item<double>()}};
}

void PpoAgent::save(const std::string& directory) const {
  torch::serialize::OutputArchive archive = AgentArchive::start(kAlgorithm, spec_);
  archive.write("exploration_rng", exploration_generator_.get_state());
  archive.write("learning_rng", learning_generator_.get_state());
  write_part(archive, "actor", *actor_);
  write_part(archive, "critic", *critic_);
  archive.write("log_std", log_std_.detach());
  write_part(archive, "optimizer", optimizer_);
  write_part(archive, "rollout", rollout_);
  write_part(archive, "cycle_updates", cycle_updates_);
  if (normalizer_) write_part(archive, "observation_normalizer", *normalizer_);
  if (cycle_) {  // mid-cycle: what the cycle's remaining updates use
    archive.write("advantage", cycle_->advantage);
    archive.write("value_target", cycle_->value_target);
    archive.write("order", cycle_->order);
  }
  AgentArchive::save(archive, directory);
}

void PpoAgent::load(const std::string& directory) {
  torch::serialize::InputArchive archive = AgentArchive::load(directory, kAlgorithm, spec_);
  torch::Tensor exploration, learning, log_std;
  archive.read("exploration_rng", exploration);
  archive.read("learning_rng", learning);
  exploration_generator_.set_state(exploration);
  learning_generator_.set_state(learning);
  read_part(archive, "actor", *actor_);
  read_part(archive, "critic", *critic_);
  archive.read("log_std", log_std);
  {
    torch::NoGradGuard no_grad;
    log_std_.copy_(log_std);
  }
  read_part(archive, "optimizer", optimizer_);
  read_part(archive, "rollout", rollout_);
  read_part(archive, "cycle_updates", cycle_updates_);
  if (normalizer_) read_part(archive, "observation_normalizer", *normalizer_);
  cycle_.reset();
  if (cycle_updates_.value > 0) {
    Cycle c;
    c.batch = rollout_.front(options_.rollout_steps);
    archive.read("advantage", c.advantage);
    archive.read("value_target", c.value_target);
    archive.read("order", c.order);
    cycle_ = std::move(c);
  }
}

void PpoAgent::export_policy(const std::string& path) const {
  std::optional<InputStandardization> input;
  if (normalizer_) input = normalizer_->standardization();
  export_tanh_policy(*actor_, spec_.action_dim, options_.action_scale, path, input);
}

GUIDEDRL_REGISTER(AgentRegistry, "ppo", [](ConfigReader& block, const AgentSpec& spec) {
  const PpoOptions options = PpoOptions::from_config(block, spec);
  read_autograd_backend(block);
  return std::make_unique<PpoAgent>(spec, options);
});

}  // namespace guidedrl
