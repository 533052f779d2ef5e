#pragma once

#include <string>

#include "core/agent.h"

namespace guidedrl {

// Loads `agent` from the checkpoint directory `path`. A truncated or foreign checkpoint is an
// InputError naming it, with the first line of LibTorch's message (not its stack trace).
void load_agent_checkpoint(Agent& agent, const std::string& path);

}  // namespace guidedrl
