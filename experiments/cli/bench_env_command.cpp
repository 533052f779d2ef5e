// guidedrl bench env: environment steps per second (integration, observation and cost), one
// thread, for each integrator, on the paper's plant and a built-in record.
#include <chrono>
#include <cstdio>

#include "envs/integrators.h"
#include "experiments/cli/command.h"
#include "experiments/env_setup.h"

namespace guidedrl {

namespace {

Json paper_env(const Json& integrator) {
  return {{"type", "duffing"},
          {"steps", 1000},
          {"integrator", integrator},
          {"ground_motion",
           {{"type", "record"}, {"path", "builtin:paper_like_train"}, {"interpolation", "hold"}}}};
}

// Steps per second over whole episodes, for at least `seconds` of wall time.
double measure(const Json& env_json, double seconds) {
  const auto origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"bench env", ""});
  ControlledEnv controlled = build_controlled_env(env_json, Json{{"type", "zero"}}, origin);
  Env& env = *controlled.env;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  long steps = 0;
  double checksum = 0.0;  // keeps the work observable to the optimiser
  float action = 0.0f;
  for (uint64_t episode = 0;; ++episode) {
    env.reset(episode);
    for (int k = 0; k < env.max_episode_steps(); ++k) {
      action = 0.1f * static_cast<float>(k % 7) - 0.3f;
      const Step& step = env.step(&action);
      checksum += step.observation[0] + step.info.cost;
    }
    steps += env.max_episode_steps();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (elapsed >= seconds) return checksum == 12345.678 ? 0.0 : steps / elapsed;
  }
}

int bench_env(double seconds, int substeps) {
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

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "bench", "env", "environment steps per second for RK4 and Dormand-Prince (JSON)",
    [](CLI::App& app, const CommonOptions&) -> std::function<int()> {
      auto seconds = std::make_shared<double>(2.0);
      auto substeps = std::make_shared<int>(4);
      app.add_option("--seconds", *seconds, "measuring time per integrator")
          ->check(positive_up_to(3600));
      app.add_option("--substeps", *substeps, "RK4 substeps per control step")
          ->check(integer_in(1, 1000));
      return [seconds, substeps] { return bench_env(*seconds, *substeps); };
    },
    /*reads_config=*/false);

}  // namespace guidedrl
