#include "experiments/run_directory.h"

#include <fmt/format.h>

#include <filesystem>
#include <vector>

#include "core/error.h"
#include "experiments/run_metadata.h"

namespace guidedrl {

namespace fs = std::filesystem;

namespace {

// What a run writes beside its config.json: a fresh start over a partial run removes these, and
// nothing else.
const std::vector<std::string> kRunOutputs = {"progress.csv", "monitor.csv",     "log.txt",
                                              "summary.json", "policy.ts.pt",    "eval",
                                              "checkpoints",  "train_timeseries"};

Json without_metadata(Json config) {
  config.erase("guidedrl");
  return config;
}

// A saved config.json is the config as a sweep prepared it (as given) or as a run wrote it
// (resolved); the guidedrl block says only who wrote it.
bool same_config(const Json& saved, const Json& given, const Json& resolved) {
  const Json there = without_metadata(saved);
  return there == without_metadata(given) || there == without_metadata(resolved);
}

bool holds_only(const std::string& directory, const std::string& name) {
  for (const auto& entry : fs::directory_iterator(directory)) {
    if (entry.path().filename() != name) return false;
  }
  return true;
}

}  // namespace

RunDirectory::Start RunDirectory::open(bool resume, const Json& given, const Json& resolved) {
  check_output_path(path_, "--out");
  DirectoryLock::check_not_held(path_, "--out");
  if (!fs::exists(path_) || is_empty_directory(path_)) return start_fresh(resolved);
  if (!resume) {
    throw InputError(fmt::format(
        "--out {}: the directory exists; use --resume to continue that run, or choose another "
        "directory",
        path_));
  }
  check_resumable(given, resolved);
  lock_ = std::make_unique<DirectoryLock>(path_, "--out");
  if (output_mark(path_).empty()) mark_output_of(path_, "run");
  remove_leftovers();
  check_saved_config(given, resolved);
  try {
    if (read_json_file(file("summary.json")).value("status", "") == "ok") return Start::kFinished;
  } catch (const std::exception&) {  // none yet, or damaged: the run goes on and writes it anew
  }
  if (fs::exists(file("checkpoints/last"))) return Start::kResume;
  if (fs::exists(file("checkpoints/best"))) {  // a run that has a checkpoint never starts over
    throw InputError(fmt::format(
        "--resume {}: checkpoints/last is missing; copy checkpoints/best to checkpoints/last to "
        "resume from it, or start the run afresh in another --out",
        path_));
  }
  discard_partial_run();
  write_json_atomic(file("config.json"), resolved);
  return Start::kFresh;
}

RunDirectory::Start RunDirectory::start_fresh(const Json& resolved) {
  std::error_code error;
  fs::create_directories(path_, error);
  if (error) throw InputError(fmt::format("--out {}: cannot create: {}", path_, error.message()));
  lock_ = std::make_unique<DirectoryLock>(path_, "--out");
  if (!is_empty_directory(path_)) {
    throw InputError(fmt::format(
        "--out {}: another process wrote into the directory while this run started; choose "
        "another directory",
        path_));
  }
  mark_output_of(path_, "run");
  write_json_atomic(file("config.json"), resolved);
  return Start::kFresh;
}

void RunDirectory::check_resumable(const Json& given, const Json& resolved) const {
  const std::string mark = output_mark(path_);
  if (mark == "run") return;
  if (!mark.empty()) {
    throw InputError(fmt::format(
        "--resume {}: the directory is the output of `guidedrl {}`, not of a run; nothing was "
        "changed",
        path_, mark));
  }
  const bool whole_run = fs::exists(file("config.json")) && fs::exists(file("progress.csv")) &&
                         fs::exists(file("checkpoints/last/trainer.json"));
  if (whole_run) return;
  if (holds_only(path_, "config.json")) {
    try {
      if (same_config(read_json_file(file("config.json")), given, resolved)) return;
    } catch (const InputError&) {  // not a config guidedrl wrote
    }
  }
  throw InputError(fmt::format(
      "--resume {}: the directory is not a guidedrl run (it has no run mark and is not a run "
      "guidedrl wrote before marks); --resume changes only runs, so nothing was changed: give a "
      "new directory",
      path_));
}

void RunDirectory::check_saved_config(const Json& given, const Json& resolved) const {
  const std::string saved_path = file("config.json");
  if (!fs::exists(saved_path)) {
    throw InputError(fmt::format(
        "--resume {}: {} is missing; a run resumes only against the config it was started with "
        "(restore it, or start the run afresh in another --out)",
        path_, saved_path));
  }
  const Json saved = read_json_file(saved_path);
  if (same_config(saved, given, resolved)) return;
  // A run writes its config resolved, with the libraries it ran on; a sweep writes it as given.
  const bool written_by_run = saved.contains("guidedrl") && saved["guidedrl"].is_object() &&
                              saved["guidedrl"].contains("libraries");
  throw InputError(
      fmt::format("--resume {}: the config differs from the one this run was started with ({}): {}",
                  path_, saved_path,
                  first_difference(without_metadata(saved),
                                   without_metadata(written_by_run ? resolved : given))));
}

void RunDirectory::discard_partial_run() const {
  for (const auto& name : kRunOutputs) fs::remove_all(file(name));
}

void RunDirectory::remove_leftovers() const {
  for (const char* name : {"last", "best"}) remove_staging_leftovers(file("checkpoints/") + name);
  std::vector<std::string> written = kRunOutputs;
  written.push_back("config.json");
  for (const auto& entry : fs::directory_iterator(path_)) {
    const std::string name = entry.path().filename().string();
    for (const auto& file_name : written) {
      if (name.rfind(file_name + ".tmp.", 0) == 0) fs::remove(entry.path());
    }
  }
}

}  // namespace guidedrl
