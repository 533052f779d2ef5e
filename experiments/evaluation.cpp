#include "experiments/evaluation.h"

#include <filesystem>

#include "core/env.h"
#include "core/files.h"

namespace guidedrl {

namespace {

Json env_for(const EvalRecord& record, const Json& env) {
  Json out = env;
  out["ground_motion"] = record.ground_motion;
  if (record.steps) out["steps"] = *record.steps;
  return out;
}

Json metrics_of(const EpisodeResult& result) {
  Json m = result.response.to_json();
  m["total_cost"] = result.total_cost;
  if (result.terminated) m["termination_reason"] = result.termination_reason;
  return m;
}

}  // namespace

ActionFunction deterministic_policy(Agent& agent) {
  return [&agent](const std::vector<float>& observation, float* action) {
    agent.act(observation.data(), true, action);
  };
}

RecordEvaluator::RecordEvaluator(const EvalRecord& record, const EvaluationBlocks& blocks)
    : record_(record) {
  const Json env = env_for(record, blocks.env);
  BlockLocations locations;
  locations.ground_motion = record.path;
  if (record.steps) locations.steps = record.path + ".steps";
  policy_env_ = build_controlled_env(env, blocks.prior, blocks.origin, locations);
  uncontrolled_env_ = build_controlled_env(env, Json{{"type", "zero"}}, blocks.origin, locations);
  if (blocks.prior.value("type", "zero") != "zero") {
    prior_env_ = build_controlled_env(env, blocks.prior, blocks.origin, locations);
  }
  if (blocks.lqr_baseline) {
    locations.prior = blocks.lqr_baseline_path;
    lqr_env_ = build_controlled_env(env, *blocks.lqr_baseline, blocks.origin, locations);
  }
}

double RecordEvaluator::cost(Agent& agent, uint64_t seed) {
  return run_episode(*policy_env_.env, seed, deterministic_policy(agent)).total_cost;
}

Json RecordEvaluator::evaluate(Agent& agent, uint64_t seed, const std::string& directory) {
  std::filesystem::create_directories(directory);
  Timeseries series;
  const EpisodeResult policy =
      run_episode(*policy_env_.env, seed, deterministic_policy(agent), &series);
  Json metrics = metrics_of(policy);
  metrics["record"] = policy.episode_info;
  const std::vector<std::string> columns = with_env_signals(required_signals(), *policy_env_.env);
  write_file_atomic(directory + "/timeseries.csv", series.to_csv(columns));

  const auto baseline = [&](const std::string& name, ControlledEnv& controlled) {
    const EpisodeResult result = run_episode(*controlled.env, seed, zero_action(), &series);
    metrics[name] = metrics_of(result);
    if (controlled.prior && !controlled.prior->is_zero()) {
      metrics[name]["prior"] = controlled.prior->describe();
    }
    write_file_atomic(directory + "/timeseries_" + name + ".csv", series.to_csv(columns));
  };
  baseline("uncontrolled", uncontrolled_env_);
  if (prior_env_) baseline("prior", *prior_env_);
  if (lqr_env_) baseline("lqr", *lqr_env_);
  const Json uncontrolled = metrics["uncontrolled"];
  normalize_criteria(metrics, uncontrolled);
  for (const char* name : {"uncontrolled", "prior", "lqr"}) {
    if (metrics.contains(name)) normalize_criteria(metrics[name], uncontrolled);
  }
  write_json_atomic(directory + "/metrics.json", metrics);
  return metrics;
}

}  // namespace guidedrl
