#pragma once

#include <string>

#include "experiments/sweep/sweep_plan.h"

namespace guidedrl {

// Collects every point's results into DIR/results.csv (its overrides, status and every numeric
// metric of its summary.json or metrics.json) and groups them by the spec's group_by paths into
// DIR/table.csv (mean and std of every metric) and DIR/table.md (the spec's metrics as
// mean ± std, with failed and diverged counts). Simulate sweeps of linear priors also get
// DIR/unstable.csv: the points whose true closed loop is unstable, with its eigenvalues.
// Returns table.md's text.
std::string write_report(const SweepPlan& plan);

}  // namespace guidedrl
