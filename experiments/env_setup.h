#pragma once

#include <memory>
#include <string>

#include "core/env.h"

namespace guidedrl {

// An env together with the prior that guides it.
struct ControlledEnv {
  std::shared_ptr<const Prior> prior;
  std::unique_ptr<Env> env;
};

// Builds the env of `env_block`, guided by the prior of `prior_block`, which is designed for the
// env's PriorContext (its state, forces and control period). Both blocks are read in place, so
// their defaults are echoed into the document.
ControlledEnv build_controlled_env(ConfigReader env_block, ConfigReader prior_block);

// Where the blocks of a copied env and prior were set in the config, for messages: an eval
// record's ground motion and length are copied into the env block, a baseline into the prior's.
struct BlockLocations {
  std::string ground_motion = "env.ground_motion";
  std::string steps = "env.steps";
  std::string prior = "prior";
};

// The same from JSON copies (for baselines and evaluation envs that vary one block of a config).
ControlledEnv build_controlled_env(Json env_json, Json prior_json,
                                   std::shared_ptr<const ConfigOrigin> origin,
                                   const BlockLocations& locations = {});

}  // namespace guidedrl
