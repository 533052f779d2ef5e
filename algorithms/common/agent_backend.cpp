#include "algorithms/common/agent_backend.h"

namespace guidedrl {

bool read_fused_backend(ConfigReader& block, const std::vector<std::string>& unfused_keys) {
  const std::string backend = block.string("backend", "auto", {"auto", "autograd", "fused"});
  if (backend == "autograd") return false;
  if (backend == "auto") return unfused_keys.empty();
  if (!unfused_keys.empty()) {
    block.fail(unfused_keys.front(), "not implemented by the fused update (" +
                                         block.key_path("backend") +
                                         " = \"fused\"); use \"auto\" or \"autograd\"");
  }
  return true;
}

void read_autograd_backend(ConfigReader& block) {
  block.string("backend", "auto", {"auto", "autograd"});
}

}  // namespace guidedrl
