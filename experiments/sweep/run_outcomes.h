#pragma once

#include <string>
#include <vector>

#include "experiments/sweep/sweep_plan.h"

namespace guidedrl {

// How one point's last execution ended, as recorded by an executor in DIR/logs/<id>.exit.
struct RunOutcome {
  int exit_status = -1;  // 0 ok, 2 bad input, 3 diverged, 130 interrupted, other: failed
  double seconds = 0.0;
  std::string message;  // the last line the run printed on failure

  // Stopped, not failed: a run's own exit on SIGINT/SIGTERM (an executor records a point it
  // stopped before the run's handler was installed the same way).
  bool interrupted() const { return exit_status == 130; }
};

void record_outcome(const SweepPlan& plan, size_t index, const RunOutcome& outcome);
// The recorded outcome, or exit_status -1 when the point never ran here.
RunOutcome read_outcome(const SweepPlan& plan, size_t index);
// Rewrites DIR/status.csv (id, exit_status, seconds, message) from the recorded outcomes.
void write_status_table(const SweepPlan& plan);

// What an executor did in this invocation.
struct ExecutionSummary {
  size_t already_finished = 0, ran = 0, ok = 0, diverged = 0, failed = 0;
  bool interrupted = false;

  // The points of `plan` still to run; the others are counted as already finished.
  std::vector<size_t> select_unfinished(const SweepPlan& plan);
  // Counts one run that ended with `exit_status` (3: diverged).
  void count(int exit_status);
  // 0 when every run that ran ended ok or diverged, 130 when interrupted, 1 otherwise.
  int exit_status() const;
  std::string describe() const;
};

}  // namespace guidedrl
