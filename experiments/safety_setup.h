#pragma once

#include <memory>

#include "core/config.h"
#include "core/env.h"
#include "policies/safety/safety_shield.h"

namespace guidedrl {

// Builds the shield of a run config's `safety` block for `env` (nullptr when the block is absent).
// The supervisor's fallback is `safety.supervisor.fallback` (a prior block), by default the run's
// prior, at the weight `safety.supervisor.alpha` (default 1); the default is echoed into the
// document, so config.json shows the controller that was used.
std::unique_ptr<SafetyShield> build_safety_shield(ConfigDocument& doc, const Env& env);

}  // namespace guidedrl
