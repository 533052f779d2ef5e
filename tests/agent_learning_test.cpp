// LAC and SAC learn to control the Duffing plant; with the LQR prior an untrained, exploring
// actor is already safer than the uncontrolled structure (the paper's point).
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>

#include "agent_test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

// Small networks and a higher learning rate than the paper's, so that a few thousand updates
// suffice; no prior, so the RL part has the unguided range 2.
const std::string kFastLearner = R"({"action_scale": 2, "batch_size": 64, "lr_actor": 1e-3,
    "lr_critic": 1e-3, "actor": {"widths": [64, 64]}, "critic": {"widths": [64, 64]}})";

}  // namespace

TEST_CASE("LAC and SAC without a prior cut the evaluation cost of their initial policy by 30 %") {
  const TempDir dir;
  const std::string record = write_sweep_record(dir.path(), 4.0, 1.0);
  for (const std::string type : {"lac", "sac"}) {
    INFO(type);
    const auto start = std::chrono::steady_clock::now();
    ConfigDocument doc = json_document("{\"env\": " + duffing_env_json(record, 200) + "}");
    EnvAndPrior plant = make_env_and_prior(doc);
    Env& env = *plant.env;
    const AgentSpec spec{env.observation_dim(), env.action_dim(), 7};
    auto agent = make_agent_from_json(patched(kFastLearner, "{\"type\": \"" + type + "\"}"), spec);

    const double initial = run_episode(env, *agent, 0, true, false).cost;
    double final_cost = initial;
    for (int episode = 1; episode <= 20; ++episode) {
      run_episode(env, *agent, episode, false, true, 400);
      if (episode % 5 == 0) final_cost = run_episode(env, *agent, 0, true, false).cost;
      UNSCOPED_INFO("episode " << episode << ": evaluation cost " << final_cost);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO("initial cost " << initial << ", final " << final_cost << ", " << seconds << " s");
    CHECK(final_cost <= 0.7 * initial);
    CHECK(seconds < 60.0);
  }
}

TEST_CASE("with the LQR prior an untrained exploring actor stays below the uncontrolled peak") {
  const std::string shared = GUIDEDRL_SHARED_DIR;
  const std::string record = shared + "/data/paper/ground_accel_train.csv";
  if (!std::filesystem::exists(record)) {
    WARN("skipped: ../shared not found");
    return;
  }
  const std::string env_json = duffing_env_json(record, 1000);
  const std::string prior_json = R"({"type": "lqr", "alpha": 0.5, "assumed_model": {"mass": 1.6,
      "damping": -0.5, "stiffness": 181}, "Q": [[500, 0], [0, 1]], "R": 0.01})";
  const double uncontrolled_peak = 3.82;  // paper-method §7, training record

  ConfigDocument bare = json_document("{\"env\": " + env_json + "}");
  EnvAndPrior unguided = make_env_and_prior(bare);
  ConfigDocument guided_doc =
      json_document("{\"env\": " + env_json + ", \"prior\": " + prior_json + "}");
  EnvAndPrior guided = make_env_and_prior(guided_doc);

  // The paper's network (LAC defaults); range 1 with the prior, 2 without.
  auto guided_actor =
      make_agent_from_json(R"({"type": "lac", "action_scale": 1})",
                           AgentSpec{guided.env->observation_dim(), guided.env->action_dim(), 3});
  auto unguided_actor = make_agent_from_json(
      R"({"type": "lac", "action_scale": 2})",
      AgentSpec{unguided.env->observation_dim(), unguided.env->action_dim(), 3});
  const double guided_peak = run_episode(*guided.env, *guided_actor, 0, false, false).peak_abs_acc;
  const double unguided_peak =
      run_episode(*unguided.env, *unguided_actor, 0, false, false).peak_abs_acc;
  INFO("guided " << guided_peak << ", unguided " << unguided_peak);
  CHECK(guided.env->observation_dim() == 16);
  CHECK(unguided.env->observation_dim() == 12);
  CHECK(guided_peak < uncontrolled_peak);
  CHECK(unguided_peak > uncontrolled_peak);
}
