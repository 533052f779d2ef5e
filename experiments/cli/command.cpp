#include "experiments/cli/command.h"

namespace guidedrl {

CommandRegistry& CommandRegistry::instance() {
  static CommandRegistry registry;
  return registry;
}

bool CommandRegistry::add(CommandSpec spec) {
  commands_.push_back(std::move(spec));
  return true;
}

ConfigDocument load_with_overrides(const std::string& file, const CommonOptions& common) {
  ConfigDocument doc = load_config(file);
  apply_overrides(doc, common.overrides);
  return doc;
}

}  // namespace guidedrl
