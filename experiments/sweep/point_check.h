#pragma once

#include <string>
#include <vector>

#include "core/config.h"
#include "experiments/sweep/sweep_spec.h"

namespace guidedrl {

// Reads every point's config as its run would (seed, env and prior built, the run's other
// sections parsed), so that a bad axis path or value fails before anything is written or
// started, naming the point and its values (and the --sweep flag, for a value one of
// `cli_axes` set).
void check_sweep_points(const ConfigDocument& base, const SweepSpec& spec,
                        const std::vector<std::string>& cli_axes);

}  // namespace guidedrl
