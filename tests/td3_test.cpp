// TD3 and its DDPG preset: the target's smoothing, the delayed actor step, single critics, the
// preset's settings, checkpoints, and learning the optimum of a one-step task.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "algorithms/td3/td3_agent.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const AgentSpec kSpec{4, 1, 11};

std::unique_ptr<Td3Agent> make_td3(const std::string& extra = "", const std::string& type = "td3") {
  std::string json = small_agent_json(type);
  if (!extra.empty()) json = patched(json, extra);
  return make_typed_agent<Td3Agent>(json, kSpec);
}

}  // namespace

TEST_CASE("td3: target policy smoothing adds the clipped noise to the target action") {
  auto smooth = make_td3(R"({"target_noise": 5.0, "target_noise_clip": 0.05})");
  auto plain = make_td3(R"({"target_noise": 0.0})");
  auto clipped_to_zero = make_td3(R"({"target_noise": 5.0, "target_noise_clip": 0.0})");
  observe_random_transitions(*smooth, kSpec, 64, 1);
  torch::Generator generator = agent_generator(1, "test");
  const ReplayBatch& b = smooth->replay().sample(generator, true);
  const torch::Tensor noise = torch::randn({32, 1});
  // The three agents are drawn from the same seed, so their networks are equal.
  const torch::Tensor y_plain = plain->critic_target(b, noise);
  CHECK(torch::equal(smooth->critic_target(b, torch::zeros_like(noise)), y_plain));
  CHECK(torch::equal(clipped_to_zero->critic_target(b, noise), y_plain));
  CHECK(!torch::equal(smooth->critic_target(b, noise), y_plain));
}

TEST_CASE("td3: the actor and the targets step on every policy_delay-th update only") {
  auto agent = make_td3(R"({"policy_delay": 3})");
  observe_random_transitions(*agent, kSpec, 64, 2);
  const auto actor_before = snapshot(*agent->actor());
  for (int u = 1; u <= 2; ++u) {
    const UpdateStats stats = agent->update();
    CHECK(stats.count("critic_loss") == 1);
    CHECK(stats.count("actor_loss") == 0);
  }
  CHECK(changed_tensors(actor_before, *agent->actor()) == 0);
  const UpdateStats third = agent->update();
  CHECK(third.count("actor_loss") == 1);
  CHECK(changed_tensors(actor_before, *agent->actor()) == actor_before.size());
}

TEST_CASE("td3: without twin critics Q2 is never trained") {
  auto agent = make_td3(R"({"twin_critics": false})");
  observe_random_transitions(*agent, kSpec, 64, 3);
  const auto q1_before = snapshot(*agent->critic()->q1());
  const auto q2_before = snapshot(*agent->critic()->q2());
  for (int u = 0; u < 4; ++u) agent->update();
  CHECK(changed_tensors(q1_before, *agent->critic()->q1()) == q1_before.size());
  CHECK(changed_tensors(q2_before, *agent->critic()->q2()) == 0);
}

TEST_CASE("ddpg: the preset is TD3 with one critic, no delay and no smoothing") {
  ConfigDocument doc = json_document(R"({"agent": {"type": "ddpg"}})");
  ConfigReader block = doc.reader("agent");
  auto agent = make_agent(block, kSpec);
  const Json& resolved = doc.root["agent"];
  CHECK(resolved["twin_critics"] == false);
  CHECK(resolved["policy_delay"] == 1);
  CHECK(resolved["target_noise"] == 0.0);
  ConfigDocument td3 = json_document(R"({"agent": {"type": "td3"}})");
  ConfigReader td3_block = td3.reader("agent");
  make_agent(td3_block, kSpec);
  CHECK(td3.root["agent"]["twin_critics"] == true);
  CHECK(td3.root["agent"]["policy_delay"] == 2);
  CHECK(td3.root["agent"]["target_noise"] == 0.2);
}

TEST_CASE("td3: keys it has none of are refused, and policy_delay must be >= 1") {
  CHECK_THAT(input_error_of([] { make_td3(R"({"entropy_weight": 0.5})"); }),
             Catch::Contains("entropy_weight"));
  CHECK_THAT(input_error_of([] { make_td3(R"({"policy_delay": 0})"); }),
             Catch::Contains("agent.policy_delay") && Catch::Contains("[1, 1000]"));
}

TEST_CASE("td3: a checkpoint continues training identically") {
  auto agent = make_td3();
  observe_random_transitions(*agent, kSpec, 64, 4);
  for (int u = 0; u < 3; ++u) agent->update();
  TempDir dir;
  agent->save(dir.file("agent"));
  auto copy = make_td3();
  copy->load(dir.file("agent"));
  for (int u = 0; u < 3; ++u) CHECK(agent->update() == copy->update());
  float a = 0, b = 0;
  const std::vector<float> obs(kSpec.observation_dim, 0.3f);
  agent->act(obs.data(), false, &a);
  copy->act(obs.data(), false, &b);
  CHECK(a == b);
}

TEST_CASE("td3 and ddpg: learn the best action of a one-step task") {
  for (const std::string type : {"td3", "ddpg"}) {
    auto agent = make_td3(R"({"gamma": 0.0, "lr_actor": 3e-3, "lr_critic": 3e-3})", type);
    observe_bandit(*agent, kSpec, 256, 5);
    for (int round = 0; round < 60; ++round) {
      observe_bandit(*agent, kSpec, 16, 100 + round);
      for (int u = 0; u < 16; ++u) agent->update();
    }
    float action = 0;
    const std::vector<float> obs(kSpec.observation_dim, 0.0f);
    agent->act(obs.data(), true, &action);
    INFO(type << " action " << action);
    CHECK(std::abs(action - 0.5) < 0.1);
  }
}
