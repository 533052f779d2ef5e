#include <catch2/catch.hpp>
#include <cmath>

#include "experiments/env_setup.h"
#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

const auto kOrigin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", ""});

// A 3-sample-per-step record with a known shape.
std::string write_record(const TempDir& dir, int samples, double dt) {
  std::string csv = "time_s,ground_accel_m_s2\n";
  for (int i = 0; i < samples; ++i) {
    csv += std::to_string(i * dt) + "," + std::to_string(3.0 * std::sin(7.0 * i * dt)) + "\n";
  }
  const std::string path = dir.file("record.csv");
  write_text(path, csv);
  return path;
}

Json env_json(const std::string& record, const std::string& interpolation = "hold") {
  return {
      {"type", "duffing"},
      {"steps", 50},
      {"history", 3},
      {"ground_motion", {{"type", "record"}, {"path", record}, {"interpolation", interpolation}}}};
}

const Json kLqr = {{"type", "lqr"},
                   {"alpha", 0.5},
                   {"assumed_model", {{"mass", 1.6}, {"damping", -0.5}, {"stiffness", 181.0}}}};

}  // namespace

TEST_CASE("observation is the signal history, newest first, with a prior column only when guided") {
  TempDir dir;
  const std::string record = write_record(dir, 60, 0.02);
  ControlledEnv plain = build_controlled_env(env_json(record), {{"type", "zero"}}, kOrigin);
  CHECK(plain.env->observation_dim() == 9);  // 3 signals x history 3
  ControlledEnv guided = build_controlled_env(env_json(record), kLqr, kOrigin);
  CHECK(guided.env->observation_dim() == 12);

  const std::vector<float> first = guided.env->reset(1);
  // Initial history: zeros except the current ground acceleration (sample 0 = 0 here).
  for (float v : first) CHECK(v == 0.0f);

  std::vector<std::vector<double>> signals;
  const float actions[3] = {0.3f, -0.2f, 0.1f};
  std::vector<float> observation;
  for (float a : actions) {
    const Step& step = guided.env->step(&a);
    signals.push_back(step.info.signals);
    observation = step.observation;
  }
  const auto& names = guided.env->signal_names();
  const auto col = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) - names.begin();
  };
  // Block order: abs_acc, ground_acc, RL part, prior at the new state; each newest first.
  for (int j = 0; j < 3; ++j) {
    CHECK(observation[j] == Approx(signals[2 - j][col("abs_acc")]).epsilon(1e-6));
    CHECK(observation[3 + j] == Approx(signals[2 - j][col("ground_acc")]).epsilon(1e-6));
    CHECK(observation[6 + j] == Approx(actions[2 - j]).epsilon(1e-6));
  }
  // The newest prior entry is the prior's action at the new state = next step's prior part.
  const float next = 0.0f;
  const Step& step = guided.env->step(&next);
  CHECK(observation[9] == Approx(step.info.signals[col("force_prior")]).epsilon(1e-5));
  CHECK(step.info.signals[col("force")] ==
        Approx(step.info.signals[col("force_prior")] + step.info.signals[col("force_rl")]));
}

TEST_CASE("cost is w1|x| + w2|abs acc| + w3|u| and the force limit saturates the sum") {
  TempDir dir;
  Json env = env_json(write_record(dir, 60, 0.02));
  env["force_limit"] = 0.5;
  env["cost_weights"] = {2.0, 0.1, 0.3};
  ControlledEnv controlled = build_controlled_env(env, {{"type", "zero"}}, kOrigin);
  controlled.env->reset(0);
  const float push = 3.0f;
  for (int k = 0; k < 10; ++k) {
    const Step& step = controlled.env->step(&push);
    const auto& s = step.info.signals;  // time, x, v, abs_acc, ground_acc, force, force_rl, prior
    CHECK(s[5] == Approx(0.5));
    CHECK(s[6] == Approx(3.0));
    CHECK(step.info.cost == Approx(2.0 * std::abs(s[1]) + 0.1 * std::abs(s[3]) + 0.3 * 0.5));
    CHECK(step.reward == Approx(-step.info.cost));
  }
}

TEST_CASE("the episode ends truncated at the time limit and terminated by the divergence guard") {
  TempDir dir;
  const std::string record = write_record(dir, 60, 0.02);
  ControlledEnv stable = build_controlled_env(env_json(record), {{"type", "zero"}}, kOrigin);
  stable.env->reset(0);
  const float zero = 0.0f;
  for (int k = 0; k < 49; ++k) REQUIRE_FALSE(stable.env->step(&zero).truncated);
  CHECK(stable.env->step(&zero).truncated);

  Json unstable = env_json(record);
  unstable["stiffness"] = -400.0;  // a negative-stiffness plant runs away
  unstable["steps"] = 1000;
  unstable["divergence_bound"] = 0.5;
  ControlledEnv runaway = build_controlled_env(unstable, {{"type", "zero"}}, kOrigin);
  runaway.env->reset(0);
  bool terminated = false;
  for (int k = 0; k < 1000 && !terminated; ++k) {
    const Step& step = runaway.env->step(&zero);
    terminated = step.terminated;
    if (terminated) {
      CHECK(std::abs(step.info.signals[1]) > 0.5);
      CHECK(step.info.termination_reason.find("env.divergence_bound") != std::string::npos);
    }
  }
  CHECK(terminated);
}

TEST_CASE("RK4 and Dormand-Prince agree, and hold differs from linear interpolation") {
  TempDir dir;
  const std::string record = write_record(dir, 60, 0.02);
  const auto final_x = [&](Json env) {
    ControlledEnv c = build_controlled_env(env, {{"type", "zero"}}, kOrigin);
    c.env->reset(0);
    const float zero = 0.0f;
    double x = 0.0;
    for (int k = 0; k < 50; ++k) x = c.env->step(&zero).info.signals[1];
    return x;
  };
  Json rk4 = env_json(record, "linear");
  Json dopri = rk4;
  dopri["integrator"] = {{"type", "dopri5"}, {"rtol", 1e-10}, {"atol", 1e-12}};
  CHECK(final_x(rk4) == Approx(final_x(dopri)).epsilon(1e-6));
  CHECK(std::abs(final_x(rk4) - final_x(env_json(record, "hold"))) > 1e-5);
}

TEST_CASE("a Dormand-Prince step that cannot meet its tolerance ends the episode as diverged") {
  TempDir dir;
  Json env = env_json(write_record(dir, 60, 0.02));
  env["integrator"] = {{"type", "dopri5"}, {"rtol", 1e-300}, {"atol", 1e-300}};
  ControlledEnv stalled = build_controlled_env(env, {{"type", "zero"}}, kOrigin);
  stalled.env->reset(0);
  const float push = 1.0f;
  const Step& step = stalled.env->step(&push);
  CHECK(step.terminated);
  CHECK(step.info.termination_reason ==
        "integrator: dopri5 did not reach t = 0.02 s (step 1) within max_steps = 100000 at "
        "env.integrator.rtol = 1e-300, atol = 1e-300");
}

TEST_CASE("a stalled integrator ends a training run with status diverged, saying where") {
  TempDir dir;
  Json config = tiny_config(2);
  config["env"]["integrator"] = {{"type", "dopri5"}, {"rtol", 1e-300}, {"atol", 1e-300}};
  const Json summary = diverged_run_summary(dir, config);
  CHECK_THAT(summary["reason"].get<std::string>(),
             Catch::StartsWith("episode 1, step ") &&
                 Catch::Contains(": integrator: dopri5 did not reach t = "));
}
