// guidedrl sweep CONFIG --out DIR: expands the config's sweep block and runs every point, locally
// (processes for training, threads for simulations) or as a Slurm job array.
#include <fmt/format.h>

#include <cstdio>
#include <regex>
#include <thread>

#include "core/error.h"
#include "experiments/cli/command.h"
#include "experiments/sweep/local_executor.h"
#include "experiments/sweep/point_check.h"
#include "experiments/sweep/simulation_pool.h"
#include "experiments/sweep/slurm_script.h"
#include "experiments/sweep/sweep_plan.h"
#include "experiments/sweep/sweep_report.h"

namespace guidedrl {

namespace {

struct SweepOptions {
  std::string config, out, executor = "local";
  std::vector<std::string> axes;
  int jobs = 0;
  bool resume = false, dry_run = false, submit = false;
  SlurmOptions slurm;
  std::string slurm_flags;  // the Slurm-only flags given: they need --executor slurm
};

// sbatch's --time formats: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
CLI::Validator slurm_time() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        static const std::regex format(R"(\d+(:\d{1,2}){0,2}|\d+-\d{1,2}(:\d{1,2}){0,2})");
        return std::regex_match(text, format)
                   ? ""
                   : text + ": expected MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS";
      },
      "TIME");
}

int submit(const std::string& script) {
  const std::string command = "sbatch " + shell_line({script}) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw InputError("--submit: cannot run sbatch");
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) std::fputs(buffer, stdout);
  const int status = pclose(pipe);
  if (status != 0) {
    std::fprintf(stderr, "guidedrl: error: --submit: sbatch failed (is Slurm installed?)\n");
    return 1;
  }
  return 0;
}

int sweep(const SweepOptions& options, const CommonOptions& common) {
  ConfigDocument doc = load_with_overrides(options.config, common);
  const SweepSpec spec = read_sweep(doc, options.axes);
  if (options.jobs < 0) throw InputError(fmt::format("-j {}: expected >= 1", options.jobs));
  const int jobs = options.jobs > 0
                       ? options.jobs
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (options.executor != "slurm") {
    if (options.submit) throw InputError("--submit: only with --executor slurm");
    if (!options.slurm_flags.empty()) {
      throw InputError(fmt::format("{}: only with --executor slurm", options.slurm_flags));
    }
  }
  check_sweep_points(doc, spec, options.axes);
  const SweepPlan plan = SweepPlan::create(doc, spec, options.out, options.resume);
  size_t finished = 0;
  for (size_t i = 0; i < plan.size(); ++i) finished += plan.finished(i) ? 1 : 0;
  std::printf("%s: %zu points (%s), %zu finished; commands in %s/commands.txt\n",
              plan.directory().c_str(), plan.size(), spec.command.c_str(), finished,
              plan.directory().c_str());
  if (options.executor == "slurm") {
    SlurmOptions slurm = options.slurm;
    slurm.concurrency = jobs;
    const std::string script = write_slurm_array(plan, slurm);
    if (script.empty()) {
      std::printf("every point is finished; nothing to submit\n");
      return 0;
    }
    std::printf("job array: %s\n", script.c_str());
    return options.submit && !options.dry_run ? submit(script) : 0;
  }
  if (options.dry_run) return 0;
  const ExecutionSummary summary =
      spec.command == "simulate" ? run_simulations(plan, jobs) : run_processes(plan, jobs);
  std::printf("%s: %s\n", plan.directory().c_str(), summary.describe().c_str());
  if (!summary.interrupted) write_report(plan);
  if (summary.failed > 0) {
    std::fprintf(stderr, "guidedrl: %zu runs failed; see %s/status.csv and logs/\n", summary.failed,
                 plan.directory().c_str());
  }
  return summary.exit_status();
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "", "sweep", "expand a config's sweep block and run every point (local or Slurm)",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto o = std::make_shared<SweepOptions>();
      app.add_option("config", o->config, "experiment config with a sweep block (JSON)")
          ->required();
      app.add_option("--out", o->out, "sweep directory")->required();
      app.add_option("--sweep", o->axes, "add an axis: path.to.key=v1,v2,... (repeatable)");
      app.add_option("-j,--jobs", o->jobs,
                     "runs at a time (default: number of cores; Slurm: the array's limit)");
      app.add_option("--executor", o->executor, "local or slurm")
          ->check(CLI::IsMember({"local", "slurm"}));
      app.add_flag("--resume", o->resume, "run only the points not finished yet");
      app.add_flag("--dry-run", o->dry_run, "expand and write the plan, run nothing");
      app.add_flag("--submit", o->submit, "with --executor slurm: submit the array with sbatch");
      const std::vector<CLI::Option*> slurm_flags = {
          app.add_option("--cpus-per-task", o->slurm.cpus_per_task, "Slurm: CPUs per task")
              ->check(integer_in(1, 1024)),
          app.add_option("--partition", o->slurm.partition, "Slurm: partition"),
          app.add_option("--time", o->slurm.time,
                         "Slurm: wall-time limit per task (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or "
                         "D-HH:MM:SS)")
              ->check(slurm_time())};
      return [o, slurm_flags, &common] {
        std::vector<std::string> given;
        for (const CLI::Option* flag : slurm_flags) {
          if (flag->count() > 0) given.push_back(flag->get_name());
        }
        o->slurm_flags = fmt::format("{}", fmt::join(given, ", "));
        return sweep(*o, common);
      };
    });

}  // namespace guidedrl
