#pragma once

#include "experiments/sweep/run_outcomes.h"
#include "experiments/sweep/sweep_plan.h"

namespace guidedrl {

// Runs the unfinished points of a simulate-only sweep in this process on `threads` threads:
// simulations take milliseconds, so starting a process for each would cost more than the work.
// Stops taking new points on SIGINT/SIGTERM.
ExecutionSummary run_simulations(const SweepPlan& plan, int threads);

}  // namespace guidedrl
