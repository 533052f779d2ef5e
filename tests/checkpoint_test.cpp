// Checkpoints continue training identically; the exported TorchScript policy acts as the agent.
#include <torch/script.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "agent_test_support.h"
#include "core/error.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

struct Plant {
  ConfigDocument doc;
  EnvAndPrior env;
};

// The unguided Duffing plant on a 4 s sweep, 100 steps per episode.
Plant sweep_plant(const TempDir& dir) {
  const std::string record = write_sweep_record(dir.path(), 4.0, 1.0);
  Plant p{json_document("{\"env\": " + duffing_env_json(record, 100) + "}"), {}};
  p.env = make_env_and_prior(p.doc);
  return p;
}

std::vector<UpdateStats> train(Env& env, Agent& agent, int first_episode, int episodes) {
  std::vector<UpdateStats> stats;
  for (int e = first_episode; e < first_episode + episodes; ++e) {
    run_episode(env, agent, e, false, true, 64, [&](const UpdateStats& s) { stats.push_back(s); });
  }
  return stats;
}

}  // namespace

TEST_CASE("a resumed training continues exactly as an uninterrupted one") {
  for (const std::string type : {"lac", "sac"}) {
    INFO(type);
    const std::string block = small_agent_json(type);
    const TempDir dir;
    Plant plant = sweep_plant(dir);
    Env& env = *plant.env.env;
    const AgentSpec spec{env.observation_dim(), env.action_dim(), 11};

    auto straight = make_agent_from_json(block, spec);
    const std::vector<UpdateStats> expected = train(env, *straight, 0, 6);  // 600 steps

    auto first = make_agent_from_json(block, spec);
    std::vector<UpdateStats> resumed = train(env, *first, 0, 3);  // 300 steps
    const std::string checkpoint = dir.file("checkpoint");
    first->save(checkpoint);
    first.reset();
    auto second = make_agent_from_json(block, spec);
    second->load(checkpoint);
    const std::vector<UpdateStats> rest = train(env, *second, 3, 3);
    resumed.insert(resumed.end(), rest.begin(), rest.end());

    REQUIRE(expected.size() == 600 - 63);
    REQUIRE(resumed.size() == expected.size());
    size_t mismatches = 0;
    for (size_t i = 0; i < expected.size(); ++i) mismatches += expected[i] != resumed[i];
    CHECK(mismatches == 0);
    CHECK(expected.back().at("critic_loss") != expected.front().at("critic_loss"));
  }
}

TEST_CASE("loading rejects a missing checkpoint and another algorithm's") {
  const AgentSpec spec{6, 1, 1};
  auto lac = make_agent_from_json(small_agent_json("lac"), spec);
  const TempDir scratch;
  const std::string missing = scratch.file("nothing");
  CHECK_THROWS_WITH(lac->load(missing), missing + ": not an agent checkpoint (agent.pt not found)");
  auto sac = make_agent_from_json(small_agent_json("sac"), spec);
  const std::string dir = scratch.file("sac");
  sac->save(dir);
  CHECK_THROWS_WITH(lac->load(dir), dir +
                                        "/agent.pt: checkpoint of a \"sac\" agent; this agent "
                                        "is \"lac\"");
  auto wide = make_agent_from_json(small_agent_json("sac"), AgentSpec{7, 1, 1});
  CHECK_THROWS_WITH(wide->load(dir), Catch::StartsWith(dir + "/agent.pt: checkpoint for "
                                                             "observation_dim 6"));
}

TEST_CASE("the exported policy runs under torch::jit::load to the agent's actions") {
  at::set_num_threads(1);
  for (const std::string& block :
       {std::string(R"({"type": "lac", "action_scale": 2})"), small_agent_json("sac")}) {
    INFO(block);
    const TempDir dir;
    Plant plant = sweep_plant(dir);
    Env& env = *plant.env.env;
    const AgentSpec spec{env.observation_dim(), env.action_dim(), 5};
    auto agent = make_agent_from_json(block, spec);
    if (block.find("sac") != std::string::npos) train(env, *agent, 0, 2);  // moved off the init
    const std::string path = dir.file("policy.ts.pt");
    agent->export_policy(path);

    torch::jit::Module policy = torch::jit::load(path);
    const torch::Tensor obs = 2.0 * torch::randn({1000, spec.observation_dim});
    const torch::Tensor exported = policy.forward({obs}).toTensor();
    REQUIRE(exported.sizes() == torch::IntArrayRef({1000, 1}));
    double worst = 0.0, spread = 0.0;
    for (int i = 0; i < 1000; ++i) {
      float action = 0.0f;
      const torch::Tensor row = obs[i].contiguous();
      agent->act(row.data_ptr<float>(), true, &action);
      worst = std::max(worst, std::abs(action - exported[i][0].item<double>()));
      spread = std::max(spread, std::abs(static_cast<double>(action)));
    }
    CHECK(worst <= 1e-6);
    CHECK(spread > 1e-3);  // the actions are not all zero
  }
}
