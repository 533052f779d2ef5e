#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/agent.h"
#include "core/config.h"
#include "experiments/csv_log.h"
#include "experiments/env_setup.h"
#include "experiments/evaluation.h"
#include "experiments/held_transitions.h"
#include "experiments/run_options.h"
#include "policies/safety/safety_shield.h"

namespace guidedrl {

// How a run ended (summary.json "status").
enum class RunStatus { kOk, kDiverged, kInterrupted, kFailed };
const char* to_string(RunStatus status);

// `guidedrl run`: trains an agent on the configured env (paper-method §5), evaluates it every
// eval.every episodes, keeps the best checkpoint by evaluation cost, then tests the best policy
// against its baselines. The run directory is described in the README ("Results layout").
class Trainer {
 public:
  // Builds and validates everything from the config (InputError on bad input) without touching
  // the run directory.
  Trainer(ConfigDocument doc, std::string run_directory);
  ~Trainer();

  // Trains in the run directory, afresh or (with `resume`) from checkpoints/last as
  // RunDirectory::open decides, holding its lock, and writes summary.json last.
  // Returns the process exit status: 0 ok, 1 failed, 3 diverged, 130 interrupted.
  int run(bool resume);

 private:
  struct EpisodeRecord;
  struct State;

  void train_episode(int episode);
  void write_training_series(int episode, const Timeseries& series,
                             const Timeseries& uncontrolled) const;
  std::string checkpoint_path(const std::string& name) const;
  // Writes DIR/checkpoints/NAME whole or not at all, its manifest last.
  void save_checkpoint(const std::string& name) const;
  // InputError naming the checkpoint and what to do when it does not match its manifest.
  void verify_checkpoint(const std::string& name) const;
  // Loads a checkpoint, verified against its manifest; false when there is none of that name.
  bool load_checkpoint(const std::string& name);
  void open_logs(bool resume);
  Json test_and_summarise(RunStatus status, const std::string& reason);
  Json safety_totals() const;

  ConfigDocument doc_;
  Json given_config_;  // as given, before the readers filled in defaults
  std::string directory_;
  uint64_t seed_ = 0;
  TrainOptions train_;
  EvalOptions eval_;
  TestOptions test_;
  ControlledEnv env_;
  ControlledEnv uncontrolled_env_;  // the training records without control, for safety metrics
  std::vector<std::unique_ptr<RecordEvaluator>> evaluators_;       // eval.records
  std::vector<std::unique_ptr<RecordEvaluator>> test_evaluators_;  // test.records
  std::unique_ptr<Agent> agent_;
  std::unique_ptr<State> state_;
  std::unique_ptr<CsvLog> progress_;
  std::unique_ptr<CsvLog> monitor_;
  HeldTransitions held_{0, 0};
  std::unique_ptr<SafetyShield> shield_;  // the `safety` block; null without one
};

}  // namespace guidedrl
