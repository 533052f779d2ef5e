#pragma once

#include "core/config.h"
#include "core/env.h"

namespace guidedrl {

// Reads the sections of a run config that a command uses no further (`simulate` on a run's
// config: agent, train, eval, test, safety) with the parsers `guidedrl run` uses, so that a typo
// or a bad value in them is an error there too, and builds the envs of the eval and test records
// as a run does. Works on a copy: the command's resolved config keeps only what it used.
void check_run_sections(const ConfigDocument& doc, const Env& env);

}  // namespace guidedrl
