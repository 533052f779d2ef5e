// The optimised LAC and SAC updates (flat parameter buffers with fused Adam and Polyak, frozen
// critics, LAC's one actor pass on [s; s'] and no graph for sg(L(s, a))) against straightforward
// ones written from algorithms.md with plain torch modules, torch::optim::Adam and per-tensor
// Polyak, fed the same batches and noise: each pair must follow the same trajectory over 100
// updates.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/lac/lac_agent.h"
#include "algorithms/sac/sac_agent.h"
#include "policies/dual_variable.h"
#include "policies/polyak.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{6, 1, 7};
constexpr double kTolerance = 1e-5;

// The per-tensor Polyak update (flat_optimizer_test holds the fused one to it); tau = 1 copies.
void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to) {
  polyak_update(to, from, 1.0);
}

// What both references share: the actor and its Adam, the entropy weight, and a copy of the
// agent's replay buffer and learning stream, so that batches and noise are the agent's.
struct ReferenceBase {
  OffPolicyOptions o;
  int64_t observed_steps;
  SquashedGaussianActor actor;
  torch::optim::Adam actor_optimizer;
  DualVariable entropy_weight;
  torch::Generator learning = agent_generator(kSpec.seed, "learning");
  ReplayBuffer replay;

  explicit ReferenceBase(OffPolicyAgent& agent)
      : o(agent.options()),
        observed_steps(agent.stored_transitions()),
        actor(kSpec.observation_dim, kSpec.action_dim, o.actor),
        actor_optimizer(actor->parameters(), torch::optim::AdamOptions(o.lr_actor)),
        entropy_weight(o.entropy_weight, o.lr_actor),
        replay(o.replay_capacity, kSpec.observation_dim, kSpec.action_dim, o.batch_size) {
    copy_parameters(*agent.actor(), *actor);
    torch::serialize::OutputArchive stored;
    agent.replay().save(stored);
    auto stored_again = reread(stored);
    replay.load(stored_again, "reference replay");
  }

  // The decayed learning-rate factor (1 without decay), applied to the actor and the entropy
  // weight.
  double decay() {
    const double factor =
        o.lr_decay_steps == 0 ? 1.0 : 1.0 - static_cast<double>(observed_steps) / o.lr_decay_steps;
    set_adam_learning_rate(actor_optimizer, o.lr_actor * factor);
    entropy_weight.set_learning_rate(o.lr_actor * factor);
    return factor;
  }
  torch::Tensor noise(int64_t rows) {
    return torch::empty({rows, kSpec.action_dim}).normal_(0.0, 1.0, learning);
  }
};

// LAC written out plainly: separate actor passes on s and s', full critic graphs (the critic's
// gradients from the actor step are computed, then discarded), one Adam per network.
struct ReferenceLac : ReferenceBase {
  double alpha3 = LacOptions{}.alpha3;
  SquashedGaussianActor target_actor;
  LyapunovCritic critic, target_critic;
  torch::optim::Adam critic_optimizer;
  DualVariable lambda;

  ReferenceLac(LacAgent& agent, double initial_lambda)
      : ReferenceBase(agent),
        target_actor(kSpec.observation_dim, kSpec.action_dim, o.actor),
        critic(kSpec.observation_dim, kSpec.action_dim, o.critic),
        target_critic(kSpec.observation_dim, kSpec.action_dim, o.critic),
        critic_optimizer(critic->parameters(), torch::optim::AdamOptions(o.lr_critic)),
        lambda(initial_lambda, o.lr_actor, 1.0) {
    copy_parameters(*agent.target_actor(), *target_actor);
    copy_parameters(*agent.critic(), *critic);
    copy_parameters(*agent.target_critic(), *target_critic);
  }

  UpdateStats update() {
    const double factor = decay();
    set_adam_learning_rate(critic_optimizer, o.lr_critic * factor);
    lambda.set_learning_rate(o.lr_actor * factor);
    const ReplayBatch& b = replay.sample(learning, o.replay_with_replacement);
    const int64_t n = o.batch_size;

    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const auto next = target_actor->sample(b.next_observation, noise(n));
      target = b.cost +
               o.gamma * (1.0 - b.done) * target_critic->forward(b.next_observation, next.action);
    }
    const torch::Tensor critic_loss =
        (critic->forward(b.observation, b.action) - target).square().mean();
    critic_optimizer.zero_grad();
    critic_loss.backward();
    critic_optimizer.step();

    const torch::Tensor actor_noise = noise(2 * n);
    const auto on_s = actor->sample(b.observation, actor_noise.narrow(0, 0, n));
    const auto on_next = actor->sample(b.next_observation, actor_noise.narrow(0, n, n));
    const torch::Tensor delta =
        (critic->forward(b.next_observation, on_next.action) -
         critic->forward(b.observation, b.action).detach() + alpha3 * b.cost)
            .mean();
    const torch::Tensor actor_loss =
        lambda.value() * delta + entropy_weight.value() * on_s.log_prob.mean();
    actor_optimizer.zero_grad();
    actor_loss.backward();
    actor_optimizer.step();

    entropy_weight.update(on_s.log_prob.mean().item<double>() + o.target_entropy);
    const double lambda_loss = lambda.update(delta.item<double>());
    polyak_update(*target_actor, *actor, o.tau);
    polyak_update(*target_critic, *critic, o.tau);
    return {{"critic_loss", critic_loss.item<double>()},
            {"actor_loss", actor_loss.item<double>()},
            {"lyapunov_decrease", delta.item<double>()},
            {"lambda_loss", lambda_loss}};
  }
};

// SAC v2 written out plainly, the twin critics' gradients from the actor step discarded too.
struct ReferenceSac : ReferenceBase {
  TwinQCritic critic, target_critic;
  torch::optim::Adam critic_optimizer;

  explicit ReferenceSac(SacAgent& agent)
      : ReferenceBase(agent),
        critic(kSpec.observation_dim, kSpec.action_dim, o.critic),
        target_critic(kSpec.observation_dim, kSpec.action_dim, o.critic),
        critic_optimizer(critic->parameters(), torch::optim::AdamOptions(o.lr_critic)) {
    copy_parameters(*agent.critic(), *critic);
    copy_parameters(*agent.target_critic(), *target_critic);
  }

  UpdateStats update() {
    const double factor = decay();
    set_adam_learning_rate(critic_optimizer, o.lr_critic * factor);
    const ReplayBatch& b = replay.sample(learning, o.replay_with_replacement);
    const int64_t n = o.batch_size;
    const double beta = entropy_weight.value();

    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const auto next = actor->sample(b.next_observation, noise(n));
      const auto [q1, q2] = target_critic->forward(b.next_observation, next.action);
      target = b.reward + o.gamma * (1.0 - b.done) * (torch::min(q1, q2) - beta * next.log_prob);
    }
    const auto [q1, q2] = critic->forward(b.observation, b.action);
    const torch::Tensor critic_loss = (q1 - target).square().mean() + (q2 - target).square().mean();
    critic_optimizer.zero_grad();
    critic_loss.backward();
    critic_optimizer.step();

    const auto sample = actor->sample(b.observation, noise(n));
    const auto [a1, a2] = critic->forward(b.observation, sample.action);
    const torch::Tensor actor_loss = (beta * sample.log_prob - torch::min(a1, a2)).mean();
    actor_optimizer.zero_grad();
    actor_loss.backward();
    actor_optimizer.step();

    entropy_weight.update(sample.log_prob.mean().item<double>() + o.target_entropy);
    polyak_update(*target_critic, *critic, o.tau);
    return {{"critic_loss", critic_loss.item<double>()}, {"actor_loss", actor_loss.item<double>()}};
  }
};

// Every statistic the reference reports equals the agent's, to float rounding.
void check_same_stats(const UpdateStats& agent, const UpdateStats& reference, int step) {
  for (const auto& [name, value] : reference) {
    INFO("update " << step << ": " << name);
    CHECK(agent.at(name) == Approx(value).epsilon(kTolerance).margin(1e-7));
  }
}

// With 300 transitions observed of 600 decay steps, the learning rates are at half their start:
// the decay is compared too.
constexpr const char* kDecay = R"({"lr_decay_steps": 600})";

}  // namespace

TEST_CASE("the optimised LAC update follows a straightforward reference for 100 updates") {
  // λ starts below its clip at 1, so that its steps are compared too.
  auto agent = make_typed_agent<LacAgent>(
      patched(patched(small_agent_json("lac"), kDecay), R"({"lambda": 0.5})"), kSpec);
  observe_random_transitions(*agent, kSpec, 300, 3);
  ReferenceLac reference(*agent, 0.5);
  const auto actor_start = snapshot(*agent->actor());
  REQUIRE(max_parameter_difference(*agent->actor(), *reference.actor) == 0.0);

  for (int step = 0; step < 100; ++step)
    check_same_stats(agent->update(), reference.update(), step);
  CHECK(changed_tensors(actor_start, *agent->actor()) == actor_start.size());  // it did learn
  CHECK(agent->lambda() > 0.501);
  CHECK(max_parameter_difference(*agent->actor(), *reference.actor) < kTolerance);
  CHECK(max_parameter_difference(*agent->critic(), *reference.critic) < kTolerance);
  CHECK(max_parameter_difference(*agent->target_actor(), *reference.target_actor) < kTolerance);
  CHECK(max_parameter_difference(*agent->target_critic(), *reference.target_critic) < kTolerance);
  CHECK(agent->lambda() == Approx(reference.lambda.value()).epsilon(kTolerance));
  CHECK(agent->entropy_weight() == Approx(reference.entropy_weight.value()).epsilon(kTolerance));
}

TEST_CASE("the optimised SAC update follows a straightforward reference for 100 updates") {
  auto agent = make_typed_agent<SacAgent>(patched(small_agent_json("sac"), kDecay), kSpec);
  observe_random_transitions(*agent, kSpec, 300, 4);
  ReferenceSac reference(*agent);
  const auto actor_start = snapshot(*agent->actor());
  const double entropy_weight_start = agent->entropy_weight();
  REQUIRE(max_parameter_difference(*agent->critic(), *reference.critic) == 0.0);

  for (int step = 0; step < 100; ++step)
    check_same_stats(agent->update(), reference.update(), step);
  CHECK(changed_tensors(actor_start, *agent->actor()) == actor_start.size());  // it did learn
  CHECK(agent->entropy_weight() != entropy_weight_start);
  CHECK(max_parameter_difference(*agent->actor(), *reference.actor) < kTolerance);
  CHECK(max_parameter_difference(*agent->critic(), *reference.critic) < kTolerance);
  CHECK(max_parameter_difference(*agent->target_critic(), *reference.target_critic) < kTolerance);
  CHECK(agent->entropy_weight() == Approx(reference.entropy_weight.value()).epsilon(kTolerance));
}
