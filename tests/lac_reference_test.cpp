// The optimised LAC update (flat parameter buffers with fused Adam and Polyak, frozen critic,
// one actor pass on [s; s'], no graph for sg(L(s, a))) against a straightforward one written
// from algorithms.md with plain torch modules, torch::optim::Adam and per-tensor Polyak, fed the
// same batches and noise: both must follow the same trajectory over 100 updates.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/lac/lac_agent.h"
#include "policies/dual_variable.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{6, 1, 7};

void copy_parameters(torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto source = from.parameters(), target = to.parameters();
  for (size_t i = 0; i < target.size(); ++i) target[i].copy_(source[i]);
}

// LAC written out plainly: separate actor passes on s and s', full critic graphs (the critic's
// gradients from the actor step are computed, then discarded), one Adam per network.
struct ReferenceLac {
  OffPolicyOptions o;
  double alpha3 = LacOptions{}.alpha3;
  int64_t observed_steps;
  SquashedGaussianActor actor, target_actor;
  LyapunovCritic critic, target_critic;
  torch::optim::Adam actor_optimizer, critic_optimizer;
  DualVariable lambda, entropy_weight;
  torch::Generator learning = agent_generator(kSpec.seed, "learning");
  ReplayBuffer replay;

  ReferenceLac(LacAgent& agent, double initial_lambda)
      : o(agent.options()),
        observed_steps(agent.stored_transitions()),
        actor(kSpec.observation_dim, kSpec.action_dim, o.actor),
        target_actor(kSpec.observation_dim, kSpec.action_dim, o.actor),
        critic(kSpec.observation_dim, kSpec.action_dim, o.critic),
        target_critic(kSpec.observation_dim, kSpec.action_dim, o.critic),
        actor_optimizer(actor->parameters(), torch::optim::AdamOptions(o.lr_actor)),
        critic_optimizer(critic->parameters(), torch::optim::AdamOptions(o.lr_critic)),
        lambda(initial_lambda, o.lr_actor, 1.0),
        entropy_weight(o.entropy_weight, o.lr_actor),
        replay(o.replay_capacity, kSpec.observation_dim, kSpec.action_dim, o.batch_size) {
    copy_parameters(*agent.actor(), *actor);
    copy_parameters(*agent.target_actor(), *target_actor);
    copy_parameters(*agent.critic(), *critic);
    copy_parameters(*agent.target_critic(), *target_critic);
    torch::serialize::OutputArchive stored;
    agent.replay().save(stored);
    auto reread_replay = reread(stored);
    replay.load(reread_replay, "reference replay");
  }

  void update() {
    const double factor = 1.0 - static_cast<double>(observed_steps) / o.lr_decay_steps;
    set_adam_learning_rate(actor_optimizer, o.lr_actor * factor);
    set_adam_learning_rate(critic_optimizer, o.lr_critic * factor);
    lambda.set_learning_rate(o.lr_actor * factor);
    entropy_weight.set_learning_rate(o.lr_actor * factor);
    const ReplayBatch& b = replay.sample(learning, o.replay_with_replacement);
    const int64_t n = o.batch_size;

    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor noise = torch::empty({n, kSpec.action_dim}).normal_(0.0, 1.0, learning);
      const auto next = target_actor->sample(b.next_observation, noise);
      target = b.cost +
               o.gamma * (1.0 - b.done) * target_critic->forward(b.next_observation, next.action);
    }
    critic_optimizer.zero_grad();
    (critic->forward(b.observation, b.action) - target).square().mean().backward();
    critic_optimizer.step();

    const torch::Tensor noise = torch::empty({2 * n, kSpec.action_dim}).normal_(0.0, 1.0, learning);
    const auto on_s = actor->sample(b.observation, noise.narrow(0, 0, n));
    const auto on_next = actor->sample(b.next_observation, noise.narrow(0, n, n));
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
    lambda.update(delta.item<double>());
    polyak(*actor, *target_actor);
    polyak(*critic, *target_critic);
  }

  void polyak(torch::nn::Module& source, torch::nn::Module& target) const {
    torch::NoGradGuard no_grad;
    const auto s = source.parameters(), t = target.parameters();
    for (size_t i = 0; i < t.size(); ++i) t[i].mul_(1.0 - o.tau).add_(o.tau * s[i]);
  }
};

}  // namespace

TEST_CASE("the optimised LAC update follows a straightforward reference for 100 updates") {
  // λ starts below its clip at 1, so that its steps are compared too.
  auto agent =
      make_typed_agent<LacAgent>(patched(small_agent_json("lac"), R"({"lambda": 0.5})"), kSpec);
  observe_random_transitions(*agent, kSpec, 300, 3);
  ReferenceLac reference(*agent, 0.5);
  const auto actor_start = snapshot(*agent->actor());
  REQUIRE(max_parameter_difference(*agent->actor(), *reference.actor) == 0.0);

  for (int step = 0; step < 100; ++step) {
    agent->update();
    reference.update();
  }
  CHECK(changed_tensors(actor_start, *agent->actor()) == actor_start.size());  // it did learn
  CHECK(agent->lambda() > 0.501);
  CHECK(max_parameter_difference(*agent->actor(), *reference.actor) < 1e-5);
  CHECK(max_parameter_difference(*agent->critic(), *reference.critic) < 1e-5);
  CHECK(max_parameter_difference(*agent->target_actor(), *reference.target_actor) < 1e-5);
  CHECK(max_parameter_difference(*agent->target_critic(), *reference.target_critic) < 1e-5);
  CHECK(agent->lambda() == Approx(reference.lambda.value()).epsilon(1e-5));
  CHECK(agent->entropy_weight() == Approx(reference.entropy_weight.value()).epsilon(1e-5));
}
