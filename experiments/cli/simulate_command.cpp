// guidedrl simulate CONFIG --out DIR: one episode of the plant under its prior alone (no
// learning), always together with the uncontrolled response on the same record.
#include <fmt/format.h>

#include <cstdio>

#include "experiments/cli/command.h"
#include "experiments/simulation.h"

namespace guidedrl {

namespace {

void print_outcome(const std::string& out, const Json& m) {
  const Json& u = m["uncontrolled"];
  std::printf(
      "%s: peak |x| %.5g m (uncontrolled %.5g), peak abs acc %.4g m/s^2 (%.4g), RMS abs acc %.4g "
      "(%.4g), peak force %.4g N -> %s\n",
      out.c_str(), m["peak_displacement"].get<double>(), u["peak_displacement"].get<double>(),
      m["peak_abs_acceleration"].get<double>(), u["peak_abs_acceleration"].get<double>(),
      m["rms_abs_acceleration"].get<double>(), u["rms_abs_acceleration"].get<double>(),
      m["peak_force"].get<double>(), m["status"] == "ok" ? "ok" : "DIVERGED");
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "", "simulate", "run one episode under the prior alone, with the uncontrolled response",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto config = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      auto no_timeseries = std::make_shared<bool>(false);
      app.add_option("config", *config, "experiment config (JSON)")->required();
      app.add_option("--out", *out, "output directory (replaced)")->required();
      app.add_flag("--no-timeseries", *no_timeseries, "write metrics only (for large sweeps)");
      return [config, out, no_timeseries, &common] {
        const SimulationOutcome outcome =
            simulate_config(load_with_overrides(*config, common), *out, !*no_timeseries);
        print_outcome(*out, outcome.metrics);
        if (outcome.diverged) {
          std::fprintf(stderr, "guidedrl: diverged: %s\n", outcome.reason.c_str());
          return 3;
        }
        return 0;
      };
    });

}  // namespace guidedrl
