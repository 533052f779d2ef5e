#include "experiments/simulation.h"

#include "core/files.h"
#include "experiments/closed_loop.h"
#include "experiments/env_setup.h"
#include "experiments/episode.h"
#include "experiments/run_metadata.h"
#include "experiments/run_sections.h"

namespace guidedrl {

namespace {

const std::vector<std::string> kTimeseriesColumns = {"time",    "x",          "v",
                                                     "abs_acc", "ground_acc", "force"};

}  // namespace

SimulationOutcome simulate_config(ConfigDocument doc, const std::string& out,
                                  bool write_timeseries) {
  ConfigReader top = doc.top();
  const uint64_t seed = static_cast<uint64_t>(top.integer("seed", 0, Range::exact_non_negative()));
  ControlledEnv controlled = build_controlled_env(top.child("env"), top.child("prior"));
  check_run_sections(doc, *controlled.env);
  accept_run_sections(top);
  top.done();
  ControlledEnv uncontrolled =
      build_controlled_env(doc.root["env"], Json{{"type", "zero"}}, doc.origin);
  StagedDirectory staged(out, StagedDirectory::Owner{"simulate", "--out"});

  Timeseries controlled_series, uncontrolled_series;
  Timeseries* controlled_sink = write_timeseries ? &controlled_series : nullptr;
  Timeseries* uncontrolled_sink = write_timeseries ? &uncontrolled_series : nullptr;
  const EpisodeResult result = run_episode(*controlled.env, seed, zero_action(), controlled_sink);
  const EpisodeResult baseline =
      run_episode(*uncontrolled.env, seed, zero_action(), uncontrolled_sink);

  SimulationOutcome outcome;
  outcome.diverged = result.terminated;
  outcome.reason = result.termination_reason;
  Json& metrics = outcome.metrics;
  metrics = result.response.to_json();
  metrics["uncontrolled"] = baseline.response.to_json();
  normalize_criteria(metrics, metrics["uncontrolled"]);
  normalize_criteria(metrics["uncontrolled"], metrics["uncontrolled"]);
  metrics["total_cost"] = result.total_cost;
  metrics["status"] = result.terminated ? "diverged" : "ok";
  if (result.terminated) metrics["termination_reason"] = result.termination_reason;
  metrics["record"] = result.episode_info;
  metrics["prior"] = controlled.prior->describe();
  metrics["true_closed_loop"] = true_closed_loop(*controlled.env, *controlled.prior);

  write_json_atomic(staged.path() + "/config.json", resolved_config(doc));
  if (write_timeseries) {
    const std::vector<std::string> columns = with_env_signals(kTimeseriesColumns, *controlled.env);
    write_file_atomic(staged.path() + "/timeseries.csv", controlled_series.to_csv(columns));
    write_file_atomic(staged.path() + "/timeseries_uncontrolled.csv",
                      uncontrolled_series.to_csv(columns));
  }
  write_json_atomic(staged.path() + "/metrics.json", metrics);
  staged.commit();
  return outcome;
}

}  // namespace guidedrl
