#pragma once

#include <string>

#include "experiments/sweep/sweep_plan.h"

namespace guidedrl {

struct SlurmOptions {
  int concurrency = 1;    // %limit: array tasks running at once
  int cpus_per_task = 1;  // each run uses one torch thread
  std::string partition;  // empty: the cluster's default
  std::string time;       // wall-time limit per task, e.g. "01:00:00"; empty: the default
};

// Writes DIR/slurm/array.sbatch: a job array over the unfinished points of `plan`, task i running
// line i+1 of commands.txt and recording its exit status like the local executor. Returns the
// script's path, or "" when every point is finished.
std::string write_slurm_array(const SweepPlan& plan, const SlurmOptions& options);

// "0-3,5,8-9" for sorted indices.
std::string compress_indices(const std::vector<size_t>& indices);

}  // namespace guidedrl
