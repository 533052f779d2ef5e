#include "experiments/sweep/point_check.h"

#include <fmt/format.h>

#include <memory>

#include "core/error.h"
#include "experiments/env_setup.h"
#include "experiments/run_metadata.h"
#include "experiments/run_sections.h"

namespace guidedrl {

void check_sweep_points(const ConfigDocument& base, const SweepSpec& spec,
                        const std::vector<std::string>& cli_axes) {
  auto origin = std::make_shared<ConfigOrigin>(*base.origin);
  for (const std::string& assignment : cli_axes) {
    origin->overrides.push_back(
        {assignment.substr(0, assignment.find('=')), "--sweep " + assignment});
  }
  for (size_t i = 0; i < spec.size(); ++i) {
    const std::vector<SweepOverride> overrides = spec.point(i);
    try {
      ConfigDocument doc{point_config(base.root, overrides), origin};
      ConfigReader top = doc.top();
      top.integer("seed", 0, Range::exact_non_negative());
      const ControlledEnv controlled = build_controlled_env(top.child("env"), top.child("prior"));
      check_run_sections(doc, *controlled.env);
      accept_run_sections(top);
      top.done();
    } catch (const InputError& e) {
      std::vector<std::string> values;
      for (const auto& o : overrides) values.push_back(o.path + "=" + o.value.dump());
      throw InputError(
          fmt::format("sweep point {} ({}): {}", i, fmt::join(values, ", "), e.what()));
    }
  }
}

}  // namespace guidedrl
