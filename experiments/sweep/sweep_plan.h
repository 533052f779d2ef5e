#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/files.h"
#include "experiments/sweep/sweep_spec.h"

namespace guidedrl {

// An expanded sweep on disk: DIR/sweep.json (the spec and the base config), DIR/runs/<id>/ with
// each point's config.json, DIR/index.csv (each point's overrides) and DIR/commands.txt (one
// `guidedrl run|simulate` line per point).
class SweepPlan {
 public:
  // Expands `spec` over `base` (the config without its sweep block) into `directory`, and holds
  // its lock while the plan (or a copy) lives. Without `resume` the directory must not exist or
  // be empty; with it, it must hold the same sweep, and the configs of points that already started
  // are left alone. Every point's directory is marked as an output of the spec's command.
  static SweepPlan create(const ConfigDocument& base, const SweepSpec& spec,
                          const std::string& directory, bool resume);
  // Opens a sweep written by create() (for `report`).
  static SweepPlan open(const std::string& directory);

  const std::string& directory() const { return directory_; }
  const SweepSpec& spec() const { return spec_; }
  size_t size() const { return spec_.size(); }

  std::string run_id(size_t index) const;
  std::string run_directory(size_t index) const;
  std::string log_path(size_t index) const;  // the executor's capture of the run's output
  // The command of one point, as argv (argv[0]: the guidedrl executable).
  std::vector<std::string> command(size_t index) const;
  // A training point is finished when its summary.json says "ok"; a simulate point when its
  // metrics.json exists (a diverged simulation is a result, and re-running it changes nothing).
  bool finished(size_t index) const;
  // The exit status the point's own result file stands for (0 ok, 3 diverged), or nullopt
  // without one: it outranks the exit status of a process killed after writing it.
  std::optional<int> result_status(size_t index) const;

 private:
  SweepPlan(std::string directory, SweepSpec spec, std::string executable);

  std::string directory_;
  SweepSpec spec_;
  std::string executable_;
  std::shared_ptr<DirectoryLock> lock_;  // one sweep writes the directory at a time
};

// argv as one POSIX shell line (arguments quoted when needed).
std::string shell_line(const std::vector<std::string>& argv);

// The path of the running executable (so a sweep's commands call the same build).
std::string current_executable();

}  // namespace guidedrl
