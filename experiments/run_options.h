#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// A record to evaluate on: a ground-motion block plus an optional name and episode length.
struct EvalRecord {
  std::string name;    // directory name under eval/ (default: the record's own name)
  Json ground_motion;  // an env.ground_motion block
  // Episode length on this record as given (default: env.steps); the env reads and bounds it.
  std::optional<Json> steps;
  std::string path = "env.ground_motion";  // where the block was set, for messages
};

// `train.*`: the training protocol (paper-method §5).
struct TrainOptions {
  int episodes = 100;
  long learning_starts = 1000;  // updates begin once more transitions than this are stored
  int updates_per_step = 1;
  // "step": each transition is stored as it happens; "episode_end": the episode is stored when
  // it ends (the paper's released code, so learning starts in episode 2).
  std::string store = "step";
  int checkpoint_every = 10;               // episodes between `last` checkpoints (and at the end)
  std::optional<long> inject_nan_at_step;  // fault injection for tests: a NaN cost at this step

  static TrainOptions from_config(ConfigReader& block);
};

// `eval.*`: periodic deterministic evaluation that selects the best checkpoint.
struct EvalOptions {
  int every = 5;                    // episodes between evaluations
  std::vector<EvalRecord> records;  // default: the training ground motion

  static EvalOptions from_config(ConfigReader& block, const Json& training_ground_motion);
};

// `test.*`: the final evaluation of the best policy with its baselines.
struct TestOptions {
  std::vector<EvalRecord> records;  // default: the eval records
  // The "lqr" baseline: a prior block evaluated at α = 1. Default: the run's prior at α = 1
  // (absent when the run has no prior and none is given).
  std::optional<Json> lqr_baseline;
  std::string lqr_baseline_path = "prior";  // where it was set, for messages

  static TestOptions from_config(ConfigReader& block, const EvalOptions& eval,
                                 const Json& run_prior);
};

// Reads a list of records (`key`), each a ground-motion block with optional `name` and `steps`.
std::vector<EvalRecord> read_eval_records(ConfigReader& block, const std::string& key);

}  // namespace guidedrl
