#include "experiments/env_setup.h"

namespace guidedrl {

ControlledEnv build_controlled_env(ConfigReader env_block, ConfigReader prior_block) {
  PriorContext context;
  if (env_block.has("dt"))
    context.control_period = env_block.number("dt", std::nullopt, Range::positive());
  if (!prior_block.has("type")) prior_block.string("type", "zero");
  ControlledEnv built;
  built.prior = make_prior(prior_block, context);
  built.env = make_env(env_block, built.prior);
  return built;
}

ControlledEnv build_controlled_env(Json env_json, Json prior_json,
                                   std::shared_ptr<const ConfigOrigin> origin) {
  return build_controlled_env(ConfigReader(&env_json, "env", origin),
                              ConfigReader(&prior_json, "prior", origin));
}

}  // namespace guidedrl
