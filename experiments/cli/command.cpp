#include "experiments/cli/command.h"

#include <fmt/format.h>

#include <cmath>

namespace guidedrl {

CLI::Validator integer_in(long long min, long long max) {
  const std::string expected = fmt::format("expected an integer from {} to {}", min, max);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        size_t used = 0;
        long long value = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        const bool ok = used == text.size() && used > 0 && value >= min && value <= max;
        return ok ? "" : text + ": " + expected;
      },
      fmt::format("INT in [{}, {}]", min, max));
}

CLI::Validator positive_up_to(double max) {
  const std::string expected = fmt::format("expected a number > 0 and <= {}", max);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        size_t used = 0;
        double value = 0.0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        const bool ok =
            used == text.size() && used > 0 && std::isfinite(value) && value > 0.0 && value <= max;
        return ok ? "" : text + ": " + expected;
      },
      fmt::format("NUMBER in (0, {}]", max));
}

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
