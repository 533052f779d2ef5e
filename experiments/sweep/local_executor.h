#pragma once

#include "experiments/sweep/run_outcomes.h"
#include "experiments/sweep/sweep_plan.h"

namespace guidedrl {

// Runs the unfinished points of `plan` as child processes, `jobs` at a time (each child uses one
// torch thread), output captured in DIR/logs/<id>.log. A failing run does not stop the others.
// On SIGINT/SIGTERM the children are asked to stop (they save their state), waited for, and the
// summary says `interrupted`.
ExecutionSummary run_processes(const SweepPlan& plan, int jobs);

}  // namespace guidedrl
