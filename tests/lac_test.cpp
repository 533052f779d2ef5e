#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <vector>

#include "agent_test_support.h"
#include "algorithms/lac/lac_agent.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{6, 1, 42};
std::unique_ptr<LacAgent> small_lac(const std::string& patch = "{}", AgentSpec spec = kSpec) {
  return make_typed_agent<LacAgent>(patched(small_agent_json("lac"), patch), spec);
}

std::string error_of(const std::string& block) {
  return input_error_of([&] { make_agent_from_json(block, kSpec); });
}

}  // namespace

TEST_CASE("LAC defaults are the paper's released-code values, echoed into the config") {
  auto doc = json_document(R"({"agent": {"type": "lac"}})");
  ConfigReader block = doc.reader("agent");
  auto agent = make_agent(block, AgentSpec{16, 1, 0});
  const Json& a = doc.root["agent"];
  CHECK(a["gamma"] == 0.999);
  CHECK(a["alpha3"] == 0.995);
  CHECK(a["lr_actor"] == 1e-4);
  CHECK(a["lr_critic"] == 3e-4);
  CHECK(a["batch_size"] == 256);
  CHECK(a["tau"] == 5e-3);
  CHECK(a["lambda"] == 1.0);
  CHECK(a["entropy_weight"] == 2.0);
  CHECK(a["target_entropy"] == -1.0);
  CHECK(a["replay_capacity"] == 1000000);
  CHECK(a["lr_decay_steps"] == 10000000);
  CHECK(a["terminal_at_time_limit"] == true);
  CHECK(a["action_scale"] == 1.0);
  CHECK(a["actor"]["widths"] == Json::parse("[256, 256, 256]"));
  CHECK(a["actor"]["activation"] == "leaky_relu");
  CHECK(a["actor"]["log_std_min"] == -10.0);
  CHECK(a["actor"]["log_std_max"] == 1.0);
  CHECK(a["critic"]["widths"] == Json::parse("[256, 256, 256]"));
  CHECK(a["init"] == "torch_default");
}

TEST_CASE("LAC rejects unknown keys and bad values with the path and what is accepted") {
  CHECK_THAT(error_of(R"({"type": "lac", "gama": 0.9})"),
             Catch::StartsWith("test.json: agent.gama: unknown key; did you mean "
                               "\"agent.gamma\"?"));
  CHECK(error_of(R"({"type": "lac", "gamma": 1.5})") ==
        "test.json: agent.gamma = 1.5: expected a number in [0, 1]");
  CHECK(error_of(R"({"type": "lac", "batch_size": 64, "replay_capacity": 10})") ==
        "test.json: agent.replay_capacity = 10: expected an integer >= agent.batch_size = 64");
  CHECK(error_of(R"({"type": "lac", "actor": {"widths": [64], "activaton": "relu"}})")
            .find("agent.actor.activaton: unknown key") != std::string::npos);
  CHECK(error_of(R"({"type": "lca"})") ==
        "test.json: agent.type = \"lca\": did you mean \"lac\"? expected one of ddpg, lac, ppo, "
        "sac, td3");
}

TEST_CASE("with d = 1 the Lyapunov target is the cost exactly") {
  const std::vector<float> cost = {0.3f, 1.7f, 0.0f}, next = {5.0f, 2.0f, 9.0f};
  std::vector<float> y(3);
  lyapunov_target(cost.data(), std::vector<float>(3, 1.0f).data(), next.data(), 3, 0.999, y.data());
  CHECK(y == cost);
  lyapunov_target(cost.data(), std::vector<float>(3, 0.0f).data(), next.data(), 3, 0.5, y.data());
  CHECK(y[0] == Approx(2.8f));
  CHECK(y[1] == Approx(2.7f));
  CHECK(y[2] == Approx(4.5f));
}

TEST_CASE("the Lyapunov target equals its tensor expression bit for bit") {
  torch::manual_seed(2);
  const int64_t n = 1000;
  const torch::Tensor cost = torch::rand({n}), next = torch::rand({n}) * 50.0;
  const torch::Tensor done = (torch::rand({n}) < 0.2).to(torch::kFloat);
  const torch::Tensor expected = cost + 0.999 * (1.0 - done) * next;
  torch::Tensor y = torch::empty({n});
  lyapunov_target(cost.data_ptr<float>(), done.data_ptr<float>(), next.data_ptr<float>(), n, 0.999,
                  y.data_ptr<float>());
  CHECK(torch::equal(y, expected));
}

TEST_CASE("the Lyapunov decrease is mean(L' - L + alpha3 c), bit for bit the tensor expression") {
  const std::vector<float> next = {0.75f, 3.0f}, now = {1.5f, 0.25f}, cost = {1.0f, 2.0f};
  CHECK(lyapunov_decrease(next.data(), now.data(), cost.data(), 2, 0.5) ==
        Approx((0.75 - 1.5 + 0.5 + 3.0 - 0.25 + 1.0) / 2));
  for (const int64_t n : {1, 7, 255, 256, 1000}) {
    const torch::Tensor l_next = torch::rand({n}) * 50.0, l_now = torch::rand({n}) * 50.0;
    const torch::Tensor c = torch::rand({n});
    const float expected = (l_next - l_now + 0.995 * c).mean().item<float>();
    CHECK(static_cast<float>(lyapunov_decrease(l_next.data_ptr<float>(), l_now.data_ptr<float>(),
                                               c.data_ptr<float>(), n, 0.995)) == expected);
  }
}

TEST_CASE("one LAC update moves every actor and critic parameter and the targets by tau") {
  auto agent = small_lac();
  observe_random_transitions(*agent, kSpec, 100, 1);
  const auto actor = snapshot(*agent->actor()), critic = snapshot(*agent->critic());
  const size_t actor_tensors = actor.size(), critic_tensors = critic.size();
  agent->update();
  CHECK(changed_tensors(actor, *agent->actor()) == actor_tensors);
  CHECK(changed_tensors(critic, *agent->critic()) == critic_tensors);
  // The targets started equal to the networks: now (1 - τ) old + τ new.
  CHECK(polyak_deviation(actor, *agent->actor(), *agent->target_actor(), 0.005) <= 1e-7);
  CHECK(polyak_deviation(critic, *agent->critic(), *agent->target_critic(), 0.005) <= 1e-7);
  CHECK(changed_tensors(actor, *agent->target_actor()) == actor_tensors);
}

TEST_CASE("each LAC optimiser changes only its own parameters") {
  SECTION("critic learning rate 0: the critic and its target stay, the actor moves") {
    auto agent = small_lac(R"({"lr_critic": 0})");
    observe_random_transitions(*agent, kSpec, 100, 2);
    const auto actor = snapshot(*agent->actor()), critic = snapshot(*agent->critic());
    const auto target = snapshot(*agent->target_critic());
    agent->update();
    CHECK(changed_tensors(critic, *agent->critic()) == 0);
    CHECK(changed_tensors(target, *agent->target_critic()) == 0);
    CHECK(changed_tensors(actor, *agent->actor()) == actor.size());
  }
  SECTION("actor learning rate 0: actor, λ and β_H stay, the critic moves") {
    auto agent = small_lac(R"({"lr_actor": 0, "lambda": 0.5})");
    observe_random_transitions(*agent, kSpec, 100, 2);
    const auto actor = snapshot(*agent->actor()), critic = snapshot(*agent->critic());
    const double lambda = agent->lambda(), entropy_weight = agent->entropy_weight();
    const auto stats = agent->update();
    CHECK(changed_tensors(actor, *agent->actor()) == 0);
    CHECK(changed_tensors(critic, *agent->critic()) == critic.size());
    CHECK(stats.at("lambda") == lambda);
    CHECK(stats.at("entropy_weight") == entropy_weight);
  }
}

TEST_CASE("with λ = 0 only the entropy term moves the LAC actor") {
  auto frozen = small_lac(R"({"lambda": 0, "entropy_weight": 0, "learn_entropy_weight": false})");
  observe_random_transitions(*frozen, kSpec, 100, 3);
  const auto before = snapshot(*frozen->actor());
  frozen->update();
  CHECK(changed_tensors(before, *frozen->actor()) == 0);

  auto entropy_only =
      small_lac(R"({"lambda": 0, "entropy_weight": 0.5, "learn_entropy_weight": false})");
  observe_random_transitions(*entropy_only, kSpec, 100, 3);
  entropy_only->update();
  CHECK(changed_tensors(before, *entropy_only->actor()) == before.size());
}

TEST_CASE("λ follows the sign of the Lyapunov decrease and β_H the entropy gap") {
  SECTION("a large cost makes Δ > 0 and raises λ") {
    auto agent = small_lac(R"({"lambda": 0.5})");
    std::vector<float> obs(6, 0.1f), next(6, 0.1f), action = {0.0f};
    for (int i = 0; i < 64; ++i) {
      agent->observe({obs.data(), action.data(), -50.0, 50.0, next.data(), false, false, true});
    }
    const auto stats = agent->update();
    CHECK(stats.at("lyapunov_decrease") > 0.0);
    CHECK(stats.at("lambda") > 0.5);
  }
  SECTION("a falling L (large s, s' = 0) and no cost make Δ < 0 and lower λ") {
    auto agent = small_lac(R"({"lambda": 0.5, "alpha3": 0})");
    std::vector<float> obs(6, 30.0f), next(6, 0.0f), action = {0.5f};
    for (int i = 0; i < 64; ++i) {
      agent->observe({obs.data(), action.data(), 0.0, 0.0, next.data(), false, false, true});
    }
    const auto stats = agent->update();
    CHECK(stats.at("lyapunov_decrease") < 0.0);
    CHECK(stats.at("lambda") < 0.5);
  }
  SECTION("entropy below the target raises β_H, above it lowers β_H") {
    auto low = small_lac(R"({"target_entropy": 5})");
    observe_random_transitions(*low, kSpec, 100, 4);
    const auto low_stats = low->update();
    CHECK(low_stats.at("entropy") < 5.0);
    CHECK(low_stats.at("entropy_weight") > 2.0);
    auto high = small_lac(R"({"target_entropy": -50})");
    observe_random_transitions(*high, kSpec, 100, 4);
    const auto high_stats = high->update();
    CHECK(high_stats.at("entropy") > -50.0);
    CHECK(high_stats.at("entropy_weight") < 2.0);
  }
}

TEST_CASE("a fixed seed gives bit-identical LAC updates, another seed others") {
  auto a = small_lac(), b = small_lac(), c = small_lac("{}", AgentSpec{6, 1, 43});
  for (auto* agent : {a.get(), b.get(), c.get()}) observe_random_transitions(*agent, kSpec, 200, 5);
  for (int i = 0; i < 5; ++i) {
    const auto sa = a->update(), sb = b->update(), sc = c->update();
    CHECK(sa == sb);
    CHECK(sa.at("critic_loss") != sc.at("critic_loss"));
  }
}

TEST_CASE("the learning rates decay linearly to zero over lr_decay_steps") {
  auto decayed = small_lac(R"({"lr_decay_steps": 100})");
  observe_random_transitions(*decayed, kSpec, 100, 6);  // factor 1 - 100/100 = 0
  const auto actor = snapshot(*decayed->actor()), critic = snapshot(*decayed->critic());
  decayed->update();
  CHECK(changed_tensors(actor, *decayed->actor()) == 0);
  CHECK(changed_tensors(critic, *decayed->critic()) == 0);
  auto halfway = small_lac(R"({"lr_decay_steps": 200})");
  observe_random_transitions(*halfway, kSpec, 100, 6);
  halfway->update();
  CHECK(changed_tensors(actor, *halfway->actor()) == actor.size());
}

TEST_CASE("act scales the squashed action, observe stores it normalised, with LAC's done") {
  auto agent = small_lac(R"({"action_scale": 2})");
  const torch::Tensor obs = torch::randn({6});
  float action = 0.0f;
  agent->act(obs.data_ptr<float>(), true, &action);
  torch::NoGradGuard no_grad;
  const double expected = 2.0 * agent->actor()->deterministic(obs.unsqueeze(0)).item<double>();
  CHECK(action == Approx(expected).margin(1e-6));
  for (int i = 0; i < 200; ++i) {
    agent->act(obs.data_ptr<float>(), false, &action);
    CHECK(std::abs(action) < 2.0f);
  }

  std::vector<float> next(6, 0.0f);
  const float own = 1.0f, supervisor = 3.0f;
  agent->observe({obs.data_ptr<float>(), &own, -1.0, 1.0, next.data(), false, true, true});
  agent->observe({obs.data_ptr<float>(), &supervisor, -1.0, 1.0, next.data(), false, false, false});
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const ReplayBatch& b = agent->replay().sample(gen, true);
  for (int k = 0; k < 32; ++k) {
    const int64_t row = agent->replay().indices()[k].item<int64_t>();
    // Row 0: own action 1 / scale 2, truncated and stored as terminal (LAC's default);
    // row 1: the supervisor's 3 / 2 clamped to the actor's range.
    CHECK(b.action[k][0].item<float>() == (row == 0 ? 0.5f : 1.0f));
    CHECK(b.done[k].item<float>() == (row == 0 ? 1.0f : 0.0f));
  }
}
