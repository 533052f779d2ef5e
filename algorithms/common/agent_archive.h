#pragma once

#include <torch/torch.h>

#include <string>

#include "core/agent.h"

namespace guidedrl {

// The file of an agent checkpoint: one torch archive, DIR/agent.pt, that starts with the
// algorithm's name and the agent's dimensions, so that it loads only into an agent of the same
// algorithm and dimensions.
class AgentArchive {
 public:
  // An archive to fill, with its header written.
  static torch::serialize::OutputArchive start(const std::string& algorithm, const AgentSpec& spec);
  // Writes `archive` as DIR/agent.pt beside, then renamed: an interrupted save leaves the
  // previous file intact.
  static void save(torch::serialize::OutputArchive& archive, const std::string& directory);
  // Reads DIR/agent.pt; an InputError names the file when it is missing or its header does not
  // match `algorithm` and `spec`.
  static torch::serialize::InputArchive load(const std::string& directory,
                                             const std::string& algorithm, const AgentSpec& spec);
};

}  // namespace guidedrl
