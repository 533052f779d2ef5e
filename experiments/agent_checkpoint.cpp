#include "experiments/agent_checkpoint.h"

#include <fmt/format.h>

#include <exception>

#include "core/error.h"

namespace guidedrl {

void load_agent_checkpoint(Agent& agent, const std::string& path) {
  try {
    agent.load(path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw InputError(
        fmt::format("{}: cannot load the checkpoint: {}", path, what.substr(0, what.find('\n'))));
  }
}

}  // namespace guidedrl
