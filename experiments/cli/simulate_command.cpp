// guidedrl simulate CONFIG --out DIR: one episode of the plant under its prior alone (no
// learning), always together with the uncontrolled response on the same record.
#include <fmt/format.h>

#include <cstdio>

#include "core/files.h"
#include "experiments/cli/command.h"
#include "experiments/env_setup.h"
#include "experiments/episode.h"
#include "experiments/run_metadata.h"

namespace guidedrl {

namespace {

const std::vector<std::string> kTimeseriesColumns = {"time",    "x",          "v",
                                                     "abs_acc", "ground_acc", "force"};

int simulate(const std::string& config_file, const std::string& out, const CommonOptions& common) {
  ConfigDocument doc = load_with_overrides(config_file, common);
  ConfigReader top = doc.top();
  const uint64_t seed = static_cast<uint64_t>(top.integer("seed", 0, Range::non_negative()));
  ControlledEnv controlled = build_controlled_env(top.child("env"), top.child("prior"));
  accept_run_sections(top);
  top.done();
  ControlledEnv uncontrolled =
      build_controlled_env(doc.root["env"], Json{{"type", "zero"}}, doc.origin);

  Timeseries controlled_series, uncontrolled_series;
  const EpisodeResult result =
      run_episode(*controlled.env, seed, zero_action(), &controlled_series);
  const EpisodeResult baseline =
      run_episode(*uncontrolled.env, seed, zero_action(), &uncontrolled_series);

  Json metrics = result.response.to_json();
  metrics["uncontrolled"] = baseline.response.to_json();
  metrics["total_cost"] = result.total_cost;
  metrics["status"] = result.terminated ? "diverged" : "ok";
  if (result.terminated) metrics["termination_reason"] = result.termination_reason;
  metrics["record"] = result.episode_info;
  metrics["prior"] = controlled.prior->describe();

  StagedDirectory staged(out);
  write_json_atomic(staged.path() + "/config.json", resolved_config(doc));
  write_file_atomic(staged.path() + "/timeseries.csv",
                    controlled_series.to_csv(kTimeseriesColumns));
  write_file_atomic(staged.path() + "/timeseries_uncontrolled.csv",
                    uncontrolled_series.to_csv(kTimeseriesColumns));
  write_json_atomic(staged.path() + "/metrics.json", metrics);
  staged.commit();

  const auto& r = result.response;
  const auto& u = baseline.response;
  std::printf(
      "%s: peak |x| %.5g m (uncontrolled %.5g), peak abs acc %.4g m/s^2 (%.4g), RMS abs acc %.4g "
      "(%.4g), peak force %.4g N -> %s\n",
      out.c_str(), r.peak_displacement, u.peak_displacement, r.peak_abs_acceleration,
      u.peak_abs_acceleration, r.rms_abs_acceleration, u.rms_abs_acceleration, r.peak_force,
      result.terminated ? "DIVERGED" : "ok");
  if (result.terminated) {
    std::fprintf(stderr, "guidedrl: diverged: %s\n", result.termination_reason.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "", "simulate", "run one episode under the prior alone, with the uncontrolled response",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto config = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      app.add_option("config", *config, "experiment config (JSON)")->required();
      app.add_option("--out", *out, "output directory (replaced)")->required();
      return [config, out, &common] { return simulate(*config, *out, common); };
    });

}  // namespace guidedrl
