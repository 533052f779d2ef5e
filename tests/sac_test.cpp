#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/sac/sac_agent.h"
#include "core/error.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{6, 1, 42};
std::unique_ptr<SacAgent> small_sac(const std::string& patch = "{}", AgentSpec spec = kSpec) {
  return make_typed_agent<SacAgent>(patched(small_agent_json("sac"), patch), spec);
}

}  // namespace

TEST_CASE("SAC defaults are SAC v2's, echoed into the config") {
  auto doc = json_document(R"({"agent": {"type": "sac"}})");
  ConfigReader block = doc.reader("agent");
  auto agent = make_agent(block, AgentSpec{12, 1, 0});
  const Json& a = doc.root["agent"];
  CHECK(a["gamma"] == 0.99);
  CHECK(a["lr_actor"] == 3e-4);
  CHECK(a["lr_critic"] == 3e-4);
  CHECK(a["batch_size"] == 256);
  CHECK(a["tau"] == 0.005);
  CHECK(a["entropy_weight"] == 1.0);
  CHECK(a["learn_entropy_weight"] == true);
  CHECK(a["target_entropy"] == -1.0);
  CHECK(a["lr_decay_steps"] == 0);
  CHECK(a["terminal_at_time_limit"] == false);
  CHECK(a["actor"]["widths"] == Json::parse("[256, 256]"));
  CHECK(a["actor"]["activation"] == "relu");
  CHECK(a["actor"]["log_std_min"] == -20.0);
  CHECK(a["actor"]["log_std_max"] == 2.0);
  CHECK(a["critic"]["activation"] == "relu");
  // LAC's own keys are not SAC's.
  CHECK_THROWS_AS(make_agent_from_json(R"({"type": "sac", "alpha3": 1})", kSpec), InputError);
}

TEST_CASE("the SAC target on stub critics is 1.35, and the reward when d = 1") {
  const float zero = 0.0f, one = 1.0f, two = 2.0f, log_prob = -1.0f, reward = -0.7f;
  float y = 0.0f;
  soft_q_target(&zero, &zero, &one, &two, &log_prob, 1, 0.5, 0.9, &y);
  CHECK(y == Approx(1.35).epsilon(1e-7));
  soft_q_target(&zero, &zero, &two, &one, &log_prob, 1, 0.5, 0.9, &y);  // the min is Q̄2 now
  CHECK(y == Approx(1.35).epsilon(1e-7));
  soft_q_target(&reward, &one, &one, &two, &log_prob, 1, 0.5, 0.9, &y);
  CHECK(y == reward);
}

TEST_CASE("the SAC target equals its tensor expression bit for bit") {
  torch::manual_seed(3);
  const int64_t n = 1000;
  const torch::Tensor reward = torch::randn({n}), q1 = torch::randn({n}), q2 = torch::randn({n});
  const torch::Tensor log_prob = torch::randn({n}),
                      done = (torch::rand({n}) < 0.2).to(torch::kFloat);
  const torch::Tensor expected =
      reward + 0.99 * (1.0 - done) * (torch::min(q1, q2) - 0.37 * log_prob);
  torch::Tensor y = torch::empty({n});
  soft_q_target(reward.data_ptr<float>(), done.data_ptr<float>(), q1.data_ptr<float>(),
                q2.data_ptr<float>(), log_prob.data_ptr<float>(), n, 0.37, 0.99,
                y.data_ptr<float>());
  CHECK(torch::equal(y, expected));
}

TEST_CASE("one SAC update moves every actor and critic parameter and the target by tau") {
  auto agent = small_sac();
  observe_random_transitions(*agent, kSpec, 100, 1);
  const auto actor = snapshot(*agent->actor()), critic = snapshot(*agent->critic());
  agent->update();
  CHECK(changed_tensors(actor, *agent->actor()) == actor.size());
  CHECK(changed_tensors(critic, *agent->critic()) == critic.size());
  CHECK(polyak_deviation(critic, *agent->critic(), *agent->target_critic(), 0.005) <= 1e-7);
  CHECK(changed_tensors(critic, *agent->target_critic()) == critic.size());
}

TEST_CASE("each SAC optimiser changes only its own parameters") {
  SECTION("critic learning rate 0") {
    auto agent = small_sac(R"({"lr_critic": 0})");
    observe_random_transitions(*agent, kSpec, 100, 2);
    const auto actor = snapshot(*agent->actor()), critic = snapshot(*agent->critic());
    agent->update();
    CHECK(changed_tensors(critic, *agent->critic()) == 0);
    CHECK(changed_tensors(actor, *agent->actor()) == actor.size());
  }
  SECTION("actor learning rate 0") {
    auto agent = small_sac(R"({"lr_actor": 0})");
    observe_random_transitions(*agent, kSpec, 100, 2);
    const auto actor = snapshot(*agent->actor()), critic = snapshot(*agent->critic());
    const double entropy_weight = agent->entropy_weight();
    const auto stats = agent->update();
    CHECK(changed_tensors(actor, *agent->actor()) == 0);
    CHECK(changed_tensors(critic, *agent->critic()) == critic.size());
    CHECK(stats.at("entropy_weight") == entropy_weight);
  }
}

TEST_CASE("β_H rises when the SAC policy's entropy is below the target, falls above it") {
  auto low = small_sac(R"({"target_entropy": 5})");
  observe_random_transitions(*low, kSpec, 100, 4);
  const auto low_stats = low->update();
  CHECK(low_stats.at("entropy") < 5.0);
  CHECK(low_stats.at("entropy_weight") > 1.0);
  auto high = small_sac(R"({"target_entropy": -50})");
  observe_random_transitions(*high, kSpec, 100, 4);
  CHECK(high->update().at("entropy_weight") < 1.0);
}

TEST_CASE("a fixed seed gives bit-identical SAC updates, another seed others") {
  auto a = small_sac(), b = small_sac(), c = small_sac("{}", AgentSpec{6, 1, 43});
  for (auto* agent : {a.get(), b.get(), c.get()}) observe_random_transitions(*agent, kSpec, 200, 5);
  for (int i = 0; i < 5; ++i) {
    const auto sa = a->update(), sb = b->update(), sc = c->update();
    CHECK(sa == sb);
    CHECK(sa.at("critic_loss") != sc.at("critic_loss"));
  }
}

TEST_CASE("SAC bootstraps on truncation by default") {
  auto agent = small_sac();
  std::vector<float> obs(6, 0.5f), next(6, 0.0f);
  const float action = 0.25f;
  agent->observe({obs.data(), &action, -1.0, 1.0, next.data(), false, true, true});
  agent->observe({obs.data(), &action, -1.0, 1.0, next.data(), true, false, true});
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const ReplayBatch& b = agent->replay().sample(gen, true);
  for (int k = 0; k < 32; ++k) {
    const int64_t row = agent->replay().indices()[k].item<int64_t>();
    CHECK(b.done[k].item<float>() == (row == 1 ? 1.0f : 0.0f));  // only the terminated one
  }
}
