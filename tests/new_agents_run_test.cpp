// TD3, DDPG and PPO through `guidedrl run` like LAC: their own stats in progress.csv, checkpoints,
// --resume, `eval`, the exported policy and `bench update`; and their bad inputs, refused before
// anything is written.
#include <torch/script.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;
using Catch::Matchers::Contains;

namespace {

// The tiny run with `agent` as its agent block.
Json tiny_config_with(const Json& agent, int episodes) {
  Json config = tiny_config(episodes);
  config["agent"] = agent;
  return config;
}

Json small_agent(const std::string& type) {
  Json agent = {{"type", type}, {"actor", {{"widths", {16, 16}}}}, {"critic", {{"widths", {16}}}}};
  if (type == "ppo") {
    agent["rollout_steps"] = 64;
    agent["minibatch_size"] = 16;
    agent["epochs"] = 2;
  } else {
    agent["batch_size"] = 16;
  }
  return agent;
}

const std::map<std::string, std::vector<std::string>> kStats = {
    {"td3", {"critic_loss", "actor_loss", "q"}},
    {"ddpg", {"critic_loss", "actor_loss", "q"}},
    {"ppo", {"policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction"}}};

}  // namespace

TEST_CASE("td3, ddpg and ppo train, log their own stats, export, and resume exactly") {
  for (const auto& [type, stats] : kStats) {
    INFO(type);
    const Json config = tiny_config_with(small_agent(type), kInterruptedRunEpisodes);
    check_interrupted_run_resumes_exactly(config);
    TempDir dir;
    write_text(dir.file("config.json"), tiny_config_with(small_agent(type), 2).dump());
    const std::string run = dir.file("run");
    const CommandResult r = run_guidedrl("run " + dir.file("config.json") + " --out " + run);
    INFO(r.err);
    REQUIRE(r.status == 0);
    for (const auto& stat : stats) {
      const std::vector<double> column = csv_column(run + "/progress.csv", stat);
      REQUIRE(column.size() == 2);
      CHECK(std::isfinite(column.back()));  // episode 2 has updates
    }
    CHECK(read_json(run + "/summary.json")["agent_backend"] == "autograd");
    torch::jit::Module policy = torch::jit::load(run + "/policy.ts.pt");
    const torch::Tensor action = policy.forward({torch::zeros({3, 16})}).toTensor();
    CHECK(action.sizes() == torch::IntArrayRef({3, 1}));
    // `eval` of the best checkpoint on the test record reproduces the run's own test.
    const CommandResult e =
        run_guidedrl("eval " + run + " --record builtin:paper_like_test --out " + dir.file("eval"));
    INFO(e.err);
    REQUIRE(e.status == 0);
    CHECK(read_json(dir.file("eval/metrics.json"))["rms_abs_acceleration"] ==
          read_json(run + "/eval/test/metrics.json")["rms_abs_acceleration"]);
  }
}

TEST_CASE("bad agent inputs of the new algorithms: one line, exit 2, nothing written") {
  TempDir dir;
  write_text(dir.file("td3.json"), tiny_config_with(small_agent("td3"), 2).dump());
  write_text(dir.file("ppo.json"), tiny_config_with(small_agent("ppo"), 2).dump());
  write_text(dir.file("lac.json"), tiny_config(2).dump());
  struct Case {
    std::string config, flags, key;
  };
  const std::vector<Case> cases = {
      {"td3.json", "--set agent.backend=fused", "agent.backend"},
      {"td3.json", "--set agent.entropy_weight=0.5", "agent.entropy_weight"},
      {"td3.json", "--set agent.policy_delay=0", "agent.policy_delay"},
      {"td3.json", "--set agent.n_step=0", "agent.n_step"},
      {"ppo.json", "--set agent.minibatch_size=128", "agent.minibatch_size"},
      {"ppo.json", "--set agent.n_step=3", "agent.n_step"},
      {"lac.json", "--set agent.backend=fast", "agent.backend"},
      {"lac.json", "--set agent.type=sac --set agent.lyapunov_output=scalar",
       "agent.lyapunov_output"}};
  for (const Case& c : cases) {
    INFO(c.config << " " << c.flags);
    const std::string out = dir.file("out");
    const CommandResult r =
        run_guidedrl("run " + dir.file(c.config) + " --out " + out + " " + c.flags);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains(c.key));
    CHECK(line_count(r.err) == 1);
    CHECK(!std::filesystem::exists(out));
  }
}

TEST_CASE("bench update times td3, ddpg and ppo, one PPO update being one minibatch step") {
  for (const std::string type : {"td3", "ddpg", "ppo"}) {
    INFO(type);
    const std::string sizes = type == "ppo" ? "--set agent.rollout_steps=64 --set agent.epochs=1 "
                                              "--set agent.minibatch_size=16 "
                                            : "--set agent.batch_size=16 ";
    const CommandResult r =
        run_guidedrl("bench update --agent " + type + " --updates 10 --warmup 2 " + sizes +
                     "--set 'agent.actor.widths=[16]' "
                     "--set 'agent.critic.widths=[16]'");
    INFO(r.err);
    REQUIRE(r.status == 0);
    const Json report = Json::parse(r.out);
    CHECK(report["backend"] == "autograd");
    CHECK(report["gflop_per_update"].is_null());
    CHECK(report["update_ms"].get<double>() > 0);
    CHECK(report["agent_config"]["type"] == type);
  }
}
