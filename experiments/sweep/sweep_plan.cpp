#include "experiments/sweep/sweep_plan.h"

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "core/files.h"
#include "experiments/csv_text.h"
#include "experiments/run_metadata.h"

namespace guidedrl {

namespace fs = std::filesystem;

std::string shell_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& arg : argv) {
    if (!line.empty()) line += ' ';
    const bool plain = !arg.empty() && arg.find_first_not_of(
                                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_-./=:,+@%") == std::string::npos;
    if (plain) {
      line += arg;
      continue;
    }
    line += '\'';
    for (char c : arg) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += '\'';
  }
  return line;
}

std::string current_executable() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  return error ? std::string("guidedrl") : self.string();
}

SweepPlan::SweepPlan(std::string directory, SweepSpec spec, std::string executable)
    : directory_(std::move(directory)),
      spec_(std::move(spec)),
      executable_(std::move(executable)) {}

std::string SweepPlan::run_id(size_t index) const {
  const size_t width = std::max<size_t>(3, std::to_string(size() - 1).size());
  return fmt::format("{:0{}d}", index, width);
}

std::string SweepPlan::run_directory(size_t index) const {
  return directory_ + "/runs/" + run_id(index);
}

std::string SweepPlan::log_path(size_t index) const {
  return directory_ + "/logs/" + run_id(index) + ".log";
}

std::vector<std::string> SweepPlan::command(size_t index) const {
  const std::string dir = run_directory(index);
  std::vector<std::string> argv = {executable_, spec_.command, dir + "/config.json", "--out", dir};
  if (spec_.command == "run") argv.push_back("--resume");
  if (spec_.command == "simulate" && !spec_.timeseries) argv.push_back("--no-timeseries");
  return argv;
}

bool SweepPlan::finished(size_t index) const {
  const std::string dir = run_directory(index);
  if (spec_.command == "simulate") return fs::exists(dir + "/metrics.json");
  return result_status(index) == 0;
}

std::optional<int> SweepPlan::result_status(size_t index) const {
  const std::string file = spec_.command == "simulate" ? "/metrics.json" : "/summary.json";
  std::string status;
  try {
    status = read_json_file(run_directory(index) + file).value("status", "");
  } catch (const std::exception&) {  // not written yet, or not guidedrl's
    return std::nullopt;
  }
  if (status == "ok") return 0;
  if (status == "diverged") return 3;
  return std::nullopt;
}

SweepPlan SweepPlan::create(const ConfigDocument& base, const SweepSpec& spec,
                            const std::string& directory, bool resume) {
  check_output_path(directory, "--out");
  DirectoryLock::check_not_held(directory, "--out");
  const std::string dir = fs::absolute(directory).lexically_normal().string();
  Json resolved_base = resolved_config(base);
  const Json meta = resolved_base["guidedrl"];
  resolved_base.erase("guidedrl");
  const Json sweep_json = {{"spec", spec.to_json()}, {"base", resolved_base}, {"guidedrl", meta}};
  const std::string sweep_path = dir + "/sweep.json";
  if (fs::exists(sweep_path)) {
    if (!resume) {
      throw InputError(fmt::format(
          "--out {}: a sweep exists there; use --resume to continue it, or choose another "
          "directory",
          directory));
    }
    const Json saved = read_json_file(sweep_path);
    const Json there = {{"spec", saved.value("spec", Json())},
                        {"base", saved.value("base", Json())}};
    const Json here = {{"spec", sweep_json["spec"]}, {"base", sweep_json["base"]}};
    if (there != here) {
      throw InputError(
          fmt::format("--resume {}: the sweep differs from the one started there ({}): {}",
                      directory, sweep_path, first_difference(there, here)));
    }
  } else if (fs::exists(dir) && !is_empty_directory(dir)) {
    throw InputError(fmt::format("--out {}: the directory exists and is not a sweep", directory));
  }
  fs::create_directories(dir);
  SweepPlan plan(dir, spec, current_executable());
  plan.lock_ = std::make_shared<DirectoryLock>(dir, "--out");
  fs::create_directories(dir + "/runs");
  fs::create_directories(dir + "/logs");

  const std::vector<std::string> paths = spec.paths();
  std::vector<std::string> header = {"id"};
  header.insert(header.end(), paths.begin(), paths.end());
  std::string index_csv = csv_line(header);
  std::string commands;
  for (size_t i = 0; i < plan.size(); ++i) {
    const std::vector<SweepOverride> overrides = spec.point(i);
    std::vector<std::string> row = {plan.run_id(i)};
    for (const auto& o : overrides) row.push_back(cell_text(o.value));
    index_csv += csv_line(row);
    commands += shell_line(plan.command(i)) + '\n';

    const std::string run_dir = plan.run_directory(i);
    if (!fs::exists(run_dir + "/config.json")) {  // else started before: its config stays
      Json config = point_config(base.root, overrides);
      config["guidedrl"] = {{"config_directory", meta["config_directory"]},
                            {"sweep", dir},
                            {"sweep_point", plan.run_id(i)}};
      fs::create_directories(run_dir);
      write_json_atomic(run_dir + "/config.json", config);
    }
    // Also the points of a sweep started before outputs were marked.
    mark_output_of(run_dir, spec.command);
  }
  write_file_atomic(dir + "/index.csv", index_csv);
  write_file_atomic(dir + "/commands.txt", commands);
  write_json_atomic(sweep_path, sweep_json);  // last: its presence marks a complete expansion
  return plan;
}

SweepPlan SweepPlan::open(const std::string& directory) {
  const std::string dir = fs::absolute(directory).lexically_normal().string();
  const std::string sweep_path = dir + "/sweep.json";
  if (!fs::exists(sweep_path)) {
    throw InputError(directory + ": not a sweep directory (no sweep.json)");
  }
  const Json saved = read_json_file(sweep_path);
  return SweepPlan(dir, SweepSpec::from_json(saved.at("spec")), current_executable());
}

}  // namespace guidedrl
