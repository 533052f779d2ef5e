// guidedrl lqr CONFIG: the LQR prior's design on its assumed model, and what the same force
// u = -α K [q; q'] does to the true plant of the config's env (linearised at rest), as JSON.
#include <cstdio>

#include "core/row_major.h"
#include "experiments/cli/command.h"
#include "experiments/env_setup.h"
#include "experiments/run_metadata.h"
#include "policies/control/lqr_prior.h"

namespace guidedrl {

namespace {

int lqr(const std::string& config_file, const CommonOptions& common) {
  ConfigDocument doc = load_with_overrides(config_file, common);
  ConfigReader top = doc.top();
  accept_run_sections(top);
  top.done();

  // The design and the plant's linear part do not depend on the record: a built-in one stands in,
  // so that the command needs no record file.
  Json env_json = doc.root["env"];
  if (!env_json.contains("type")) env_json["type"] = "duffing";  // a prior alone: the paper's plant
  env_json["ground_motion"] = {{"type", "record"}, {"path", "builtin:paper_like_test"}};
  ConfigReader env_block(&env_json, "env", doc.origin);
  ConfigReader prior = doc.reader("prior");
  prior.string("type", "lqr", {"lqr"});
  std::optional<LqrPriorOptions> options;
  std::optional<LqrDesign> design;
  const std::unique_ptr<Env> env = make_env(env_block, [&](const PriorContext& context) {
    options = LqrPriorOptions::from_config(prior, context);
    prior.done();
    design = design_lqr(*options, prior);
    return std::shared_ptr<const Prior>();
  });
  const std::optional<LinearModel> plant = env->linearization();
  Json out = describe_lqr_design(*options, *design);
  if (plant) {
    const Eigen::MatrixXd A = from_row_major(plant->A, plant->state_dim, plant->state_dim);
    const Eigen::MatrixXd B = from_row_major(plant->B, plant->state_dim, plant->force_dim);
    const Eigen::VectorXcd closed_loop = closed_loop_eigenvalues(
        A, B, options->alpha * design->gain, options->design, options->control_period);
    out["plant_closed_loop_eigenvalues"] = eigenvalues_json(closed_loop);
    out["plant_closed_loop_stable"] = is_stable(closed_loop, options->design);
    out["open_loop_eigenvalues"] = eigenvalues_json(closed_loop_eigenvalues(
        A, B, Eigen::MatrixXd::Zero(B.cols(), A.rows()), options->design, options->control_period));
  }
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
