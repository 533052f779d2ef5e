// PPO: GAE against its closed forms, the rollout's chains, the update cycle, the supervisor's steps
// left out of the policy loss, checkpoints mid-cycle, and learning the optimum of a one-step task.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/ppo/ppo_agent.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{3, 1, 7};

std::unique_ptr<PpoAgent> make_ppo(const std::string& extra = "") {
  std::string json = R"({"type": "ppo", "rollout_steps": 8, "minibatch_size": 4, "epochs": 2,
                         "actor": {"widths": [16]}, "critic": {"widths": [16]}})";
  if (!extra.empty()) json = patched(json, extra);
  return make_typed_agent<PpoAgent>(json, kSpec);
}

torch::Tensor tensor(std::vector<float> values) { return torch::tensor(values, torch::kFloat); }

}  // namespace

TEST_CASE("ppo: GAE is the discounted return minus V at lambda 1 and the TD error at 0") {
  const torch::Tensor r = tensor({1, 2, 3}), v = tensor({0.5, 0.5, 0.5});
  const torch::Tensor next_v = tensor({0.5, 0.5, 0.7}), terminated = tensor({0, 0, 1});
  const torch::Tensor ends = tensor({0, 0, 1});
  const torch::Tensor monte_carlo = generalised_advantages(r, v, next_v, terminated, ends, 0.9, 1);
  CHECK(monte_carlo[0].item<double>() == Approx(1 + 0.9 * 2 + 0.81 * 3 - 0.5));
  CHECK(monte_carlo[1].item<double>() == Approx(2 + 0.9 * 3 - 0.5));
  CHECK(monte_carlo[2].item<double>() == Approx(3 - 0.5));
  const torch::Tensor td = generalised_advantages(r, v, next_v, terminated, ends, 0.9, 0);
  CHECK(td[0].item<double>() == Approx(1 + 0.9 * 0.5 - 0.5));
  CHECK(td[2].item<double>() == Approx(3 - 0.5));
  // A chain that ends at step 0 (not terminated) bootstraps there and carries nothing back.
  const torch::Tensor cut =
      generalised_advantages(r, v, next_v, tensor({0, 0, 0}), tensor({1, 0, 1}), 0.9, 1);
  CHECK(cut[0].item<double>() == Approx(1 + 0.9 * 0.5 - 0.5));
  CHECK(cut[2].item<double>() == Approx(3 + 0.9 * 0.7 - 0.5));
}

TEST_CASE("ppo: a transition that does not continue its predecessor starts a new chain") {
  Rollout rollout(1, 1);
  const float o[] = {0, 1, 2, 3, 7, 8}, u = 0;
  const auto add = [&](int from, int to, bool truncated) {
    Transition t;
    t.observation = &o[from];
    t.next_observation = &o[to];
    t.truncated = truncated;
    rollout.add(t, t.observation, t.next_observation, &u, 0.0, 0.0);
  };
  add(0, 1, false);
  add(1, 2, true);  // a time limit: the next one starts anew even from the same state
  add(2, 3, false);
  add(4, 5, false);  // steps in between were not shown to the agent
  add(5, 5, false);
  const Rollout::Batch b = rollout.front(5);
  const std::vector<float> expected = {0, 1, 1, 0, 1};
  for (int t = 0; t < 5; ++t) CHECK(b.chain_ends[t].item<float>() == expected[t]);
}

TEST_CASE("ppo: it asks for epochs x minibatches updates once its rollout is full") {
  auto agent = make_ppo(R"({"rollout_steps": 10, "minibatch_size": 4, "epochs": 3})");
  const UpdateSchedule schedule{1000, 1};  // an on-policy learner ignores it
  observe_bandit(*agent, kSpec, 9, 1);
  CHECK(agent->updates_due(schedule) == 0);
  observe_bandit(*agent, kSpec, 1, 2);
  REQUIRE(agent->updates_due(schedule) == 3 * 3);
  for (int u = 0; u < 8; ++u) agent->update();
  CHECK(agent->updates_due(schedule) == 1);
  agent->update();
  CHECK(agent->updates_due(schedule) == 0);
  CHECK(agent->stored_transitions() == 0);
}

TEST_CASE("ppo: the supervisor's steps train the critic but not the policy") {
  for (const bool own : {false, true}) {
    auto agent = make_ppo();
    observe_bandit(*agent, kSpec, 8, 3, own);
    const auto actor = snapshot(*agent->actor());
    const auto critic = snapshot(*agent->critic());
    const torch::Tensor log_std = agent->log_std().detach().clone();
    agent->update();
    INFO("own actions: " << own);
    CHECK(changed_tensors(critic, *agent->critic()) == critic.size());
    CHECK(changed_tensors(actor, *agent->actor()) == (own ? actor.size() : 0));
    CHECK(torch::equal(log_std, agent->log_std()) == !own);
  }
}

TEST_CASE("ppo: a checkpoint in the middle of a cycle continues it identically") {
  auto agent = make_ppo();
  observe_bandit(*agent, kSpec, 8, 4);
  agent->update();
  TempDir dir;
  agent->save(dir.file("agent"));
  auto copy = make_ppo();
  copy->load(dir.file("agent"));
  const UpdateSchedule schedule;
  CHECK(copy->updates_due(schedule) == agent->updates_due(schedule));
  for (int u = 0; u < 3; ++u) CHECK(agent->update() == copy->update());
  observe_bandit(*agent, kSpec, 8, 5);
  observe_bandit(*copy, kSpec, 8, 5);
  CHECK(agent->update() == copy->update());
}

TEST_CASE("ppo: a minibatch larger than the rollout is refused") {
  CHECK_THAT(input_error_of([] { make_ppo(R"({"rollout_steps": 8, "minibatch_size": 16})"); }),
             Catch::Contains("agent.minibatch_size") && Catch::Contains("agent.rollout_steps"));
}

TEST_CASE("ppo: learns the best action of a one-step task") {
  auto agent = make_ppo(
      R"({"rollout_steps": 64, "minibatch_size": 16, "epochs": 10, "learning_rate": 3e-3})");
  const UpdateSchedule schedule;
  for (int cycle = 0; cycle < 40; ++cycle) {
    observe_bandit(*agent, kSpec, 64, 10 + cycle);
    for (int u = agent->updates_due(schedule); u > 0; --u) agent->update();
  }
  float action = 0;
  const std::vector<float> obs(kSpec.observation_dim, 0.0f);
  agent->act(obs.data(), true, &action);
  INFO("action " << action);
  CHECK(std::abs(action - 0.5) < 0.1);
}
