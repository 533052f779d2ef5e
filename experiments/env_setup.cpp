#include "experiments/env_setup.h"

#include <fmt/format.h>

#include <algorithm>

namespace guidedrl {

ControlledEnv build_controlled_env(ConfigReader env_block, ConfigReader prior_block) {
  if (!prior_block.has("type")) prior_block.string("type", "zero");
  ControlledEnv built;
  built.env = make_env(env_block, [&](const PriorContext& context) {
    built.prior = make_prior(prior_block, context);
    return built.prior;
  });
  const std::vector<std::string>& names = built.env->signal_names();
  for (const std::string& name : required_signals()) {
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    env_block.fail("type",
                   fmt::format("the env reports no signal \"{}\"; guidedrl's outputs "
                               "read {} (it reports {})",
                               name, fmt::join(required_signals(), ", "), fmt::join(names, ", ")));
  }
  return built;
}

ControlledEnv build_controlled_env(Json env_json, Json prior_json,
                                   std::shared_ptr<const ConfigOrigin> origin,
                                   const BlockLocations& locations) {
  ConfigReader env_block(&env_json, "env", origin);
  env_block.locate("ground_motion", locations.ground_motion);
  env_block.locate("steps", locations.steps);
  return build_controlled_env(env_block, ConfigReader(&prior_json, locations.prior, origin));
}

}  // namespace guidedrl
