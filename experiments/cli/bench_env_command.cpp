// guidedrl bench env: environment steps per second (integration, observation and cost), one
// thread: of any env config (--config), or of the paper's plant on a built-in record for each
// integrator.
#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "envs/integrators.h"
#include "experiments/cli/command.h"
#include "experiments/env_setup.h"
#include "experiments/run_metadata.h"

namespace guidedrl {

namespace {

Json paper_env(const Json& integrator) {
  return {{"type", "duffing"},
          {"steps", 1000},
          {"integrator", integrator},
          {"ground_motion",
           {{"type", "record"}, {"path", "builtin:paper_like_train"}, {"interpolation", "hold"}}}};
}

// Steps per second over whole episodes, for at least `seconds` of wall time. The action varies
// so that no step is a repeat of the last.
double measure(Env& env, double seconds) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  long steps = 0;
  double checksum = 0.0;  // keeps the work observable to the optimiser
  std::vector<float> action(env.action_dim(), 0.0f);
  for (uint64_t episode = 0;; ++episode) {
    env.reset(episode);
    for (int k = 0; k < env.max_episode_steps(); ++k) {
      for (float& a : action) a = 0.1f * static_cast<float>(k % 7) - 0.3f;
      const Step& step = env.step(action.data());
      checksum += step.observation[0] + step.info.cost;
      ++steps;
      if (step.terminated) break;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (elapsed >= seconds) return checksum == 12345.678 ? 0.0 : steps / elapsed;
  }
}

double measure(const Json& env_json, double seconds) {
  const auto origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"bench env", ""});
  ControlledEnv controlled = build_controlled_env(env_json, Json{{"type", "zero"}}, origin);
  return measure(*controlled.env, seconds);
}

int bench_paper_env(double seconds, int substeps) {
  const double rk4 = measure(paper_env({{"type", "rk4"}, {"substeps", substeps}}), seconds);
  const double dopri = measure(paper_env({{"type", "dopri5"}}), seconds);
  const Json report = {{"rk4_steps_per_s", rk4},
                       {"rk4_substeps", substeps},
                       {"dopri5_steps_per_s", dopri},
                       {"dopri5_rtol", DormandPrinceOptions{}.rtol},
                       {"seconds_per_integrator", seconds},
                       {"threads", 1}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

// The config's env under its own prior, as a run builds it; the resolved env block is echoed.
int bench_config(const std::string& file, const CommonOptions& common, double seconds) {
  ConfigDocument doc = load_with_overrides(file, common);
  ConfigReader top = doc.top();
  ControlledEnv controlled = build_controlled_env(top.child("env"), top.child("prior"));
  accept_run_sections(top);
  top.done();
  const Json report = {{"config", file},
                       {"env", doc.root["env"]},
                       {"steps_per_s", measure(*controlled.env, seconds)},
                       {"seconds", seconds},
                       {"threads", 1}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "bench", "env",
    "environment steps per second of a config's env (--config), or of the paper's plant for RK4 "
    "and Dormand-Prince (JSON)",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto seconds = std::make_shared<double>(2.0);
      auto substeps = std::make_shared<int>(4);
      auto config = std::make_shared<std::string>();
      app.add_option("--seconds", *seconds, "measuring time per env")->check(positive_up_to(3600));
      CLI::Option* substeps_flag =
          app.add_option("--substeps", *substeps, "RK4 substeps per control step (paper's plant)")
              ->check(integer_in(1, 1000));
      app.add_option("--config", *config, "time this config's env (with its prior)");
      return [seconds, substeps, config, substeps_flag, &common] {
        if (config->empty() && !common.overrides.empty()) {
          throw InputError("--set: bench env takes --set only with --config");
        }
        if (!config->empty() && substeps_flag->count() > 0) {
          throw InputError(
              "--substeps: applies to the paper's plant; with --config set "
              "env.integrator.substeps with --set");
        }
        return config->empty() ? bench_paper_env(*seconds, *substeps)
                               : bench_config(*config, common, *seconds);
      };
    });

}  // namespace guidedrl
