// guidedrl lqr CONFIG: the LQR prior's design on its assumed model, and what the same force
// u = -α K [x, x'] does to the true plant of the config's env (linearised at rest), as JSON.
#include <cstdio>

#include "envs/duffing_env.h"
#include "experiments/cli/command.h"
#include "experiments/run_metadata.h"
#include "policies/control/lqr_prior.h"

namespace guidedrl {

namespace {

int lqr(const std::string& config_file, const CommonOptions& common) {
  ConfigDocument doc = load_with_overrides(config_file, common);
  ConfigReader top = doc.top();
  accept_run_sections(top);
  top.done();

  ConfigReader env = doc.reader("env");
  env.accept("type");
  env.accept("ground_motion");
  const DuffingEnvOptions env_options = DuffingEnvOptions::from_config(env);
  env.done();

  PriorContext context;
  context.control_period = env_options.dt;
  ConfigReader prior = doc.reader("prior");
  prior.string("type", "lqr", {"lqr"});
  const LqrPriorOptions options = LqrPriorOptions::from_config(prior, context);
  prior.done();
  const LqrDesign design = design_lqr(options, prior);

  // The cubic term k3 x^3 has no linear part at rest.
  const DuffingParameters& p = env_options.plant;
  const LinearOscillator plant{p.mass, p.damping, p.stiffness};
  const Eigen::VectorXcd closed_loop = closed_loop_eigenvalues(
      plant, options.alpha * design.gain, options.design, options.control_period);
  Json out = describe_lqr_design(options, design);
  out["plant_closed_loop_eigenvalues"] = eigenvalues_json(closed_loop);
  out["plant_closed_loop_stable"] = is_stable(closed_loop, options.design);
  out["open_loop_eigenvalues"] = eigenvalues_json(closed_loop_eigenvalues(
      plant, Eigen::RowVector2d::Zero(), options.design, options.control_period));
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "", "lqr", "print the LQR prior's gain and the closed-loop eigenvalues on the true plant",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto config = std::make_shared<std::string>();
      app.add_option("config", *config, "experiment config (JSON)")->required();
      return [config, &common] { return lqr(*config, common); };
    });

}  // namespace guidedrl
