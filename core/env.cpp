#include "core/env.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"

namespace guidedrl {

const std::vector<std::string>& required_signals() {
  static const std::vector<std::string> names = {"time",       "x",     "v",        "abs_acc",
                                                 "ground_acc", "force", "force_rl", "force_prior"};
  return names;
}

std::vector<int> numbered_signals(const std::vector<std::string>& names, const std::string& base) {
  std::vector<int> out;
  for (int k = 1;; ++k) {
    const auto it = std::find(names.begin(), names.end(), base + "." + std::to_string(k));
    if (it == names.end()) return out;
    out.push_back(static_cast<int>(it - names.begin()));
  }
}

double read_control_period(ConfigReader& block, std::optional<double> fallback) {
  constexpr double kMaxControlPeriod = 1e3;
  const double dt = block.number("dt", fallback, Range::positive());
  if (dt > kMaxControlPeriod) {
    block.fail("dt", fmt::format("expected a number {}",
                                 Range{0.0, kMaxControlPeriod, true, false}.describe()));
  }
  return dt;
}

int signal_index(const std::vector<std::string>& names, const std::string& name,
                 const std::string& where) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw InputError(fmt::format("{}: the env has no signal \"{}\"; it has: {}", where, name,
                                 fmt::join(names, ", ")));
  }
  return static_cast<int>(it - names.begin());
}

}  // namespace guidedrl
