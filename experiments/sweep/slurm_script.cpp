#include "experiments/sweep/slurm_script.h"

#include <fmt/format.h>

#include <filesystem>

#include "core/files.h"

namespace guidedrl {

std::string compress_indices(const std::vector<size_t>& indices) {
  std::string out;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += j == i ? std::to_string(indices[i]) : fmt::format("{}-{}", indices[i], indices[j]);
    i = j + 1;
  }
  return out;
}

std::string write_slurm_array(const SweepPlan& plan, const SlurmOptions& options) {
  std::vector<size_t> pending;
  for (size_t i = 0; i < plan.size(); ++i) {
    if (!plan.finished(i)) pending.push_back(i);
  }
  if (pending.empty()) return "";
  const std::string dir = plan.directory();
  const std::string slurm_dir = dir + "/slurm";
  std::filesystem::create_directories(slurm_dir + "/logs");
  std::string script = "#!/bin/bash\n";
  script += "#SBATCH --job-name=guidedrl-sweep\n";
  script += fmt::format("#SBATCH --array={}%{}\n", compress_indices(pending),
                        std::max(1, options.concurrency));
  script += fmt::format("#SBATCH --cpus-per-task={}\n", options.cpus_per_task);
  script += fmt::format("#SBATCH --output={}/logs/%A_%a.out\n", slurm_dir);
  if (!options.partition.empty()) script += "#SBATCH --partition=" + options.partition + "\n";
  if (!options.time.empty()) script += "#SBATCH --time=" + options.time + "\n";
  const size_t width = plan.run_id(0).size();
  script +=
      fmt::format(R"SH(
# Task i runs line i+1 of commands.txt (the points of {sweep}).
set -u
export OMP_NUM_THREADS=1
line=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" {commands})
start=$(date +%s)
bash -c "$line"
status=$?
id=$(printf '%0{width}d' "$SLURM_ARRAY_TASK_ID")
printf '{{"exit_status": %d, "seconds": %d, "message": "slurm job %s"}}\n' \
  "$status" "$(( $(date +%s) - start ))" "${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}" \
  > {logs}/"$id".exit.tmp && mv {logs}/"$id".exit.tmp {logs}/"$id".exit
exit "$status"
)SH",
                  fmt::arg("sweep", dir), fmt::arg("commands", shell_line({dir + "/commands.txt"})),
                  fmt::arg("width", width), fmt::arg("logs", shell_line({dir + "/logs"})));
  const std::string path = slurm_dir + "/array.sbatch";
  write_file_atomic(path, script);
  std::filesystem::permissions(path, std::filesystem::perms::owner_exec,
                               std::filesystem::perm_options::add);
  return path;
}

}  // namespace guidedrl
