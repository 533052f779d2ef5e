#include "experiments/sweep/run_outcomes.h"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.h"
#include "core/files.h"
#include "experiments/csv_text.h"

namespace guidedrl {

namespace {

std::string outcome_path(const SweepPlan& plan, size_t index) {
  return plan.directory() + "/logs/" + plan.run_id(index) + ".exit";
}

}  // namespace

void record_outcome(const SweepPlan& plan, size_t index, const RunOutcome& outcome) {
  std::filesystem::create_directories(plan.directory() + "/logs");
  write_json_atomic(outcome_path(plan, index), {{"exit_status", outcome.exit_status},
                                                {"seconds", outcome.seconds},
                                                {"message", outcome.message}});
}

RunOutcome read_outcome(const SweepPlan& plan, size_t index) {
  RunOutcome outcome;
  try {
    const Json json = read_json_file(outcome_path(plan, index));
    outcome.exit_status = json.value("exit_status", -1);
    outcome.seconds = json.value("seconds", 0.0);
    outcome.message = json.value("message", "");
  } catch (const InputError&) {       // not written yet, or half-written by a killed run
  } catch (const Json::exception&) {  // written by something else
  }
  return outcome;
}

void write_status_table(const SweepPlan& plan) {
  std::string csv = csv_line({"id", "exit_status", "finished", "seconds", "message"});
  for (size_t i = 0; i < plan.size(); ++i) {
    const RunOutcome o = read_outcome(plan, i);
    const int exit_status = plan.result_status(i).value_or(o.exit_status);
    csv += csv_line({plan.run_id(i), exit_status < 0 ? "" : std::to_string(exit_status),
                     plan.finished(i) ? "1" : "0",
                     o.exit_status < 0 ? "" : fmt::format("{:.1f}", o.seconds), o.message});
  }
  write_file_atomic(plan.directory() + "/status.csv", csv);
}

std::vector<size_t> ExecutionSummary::select_unfinished(const SweepPlan& plan) {
  std::vector<size_t> pending;
  for (size_t i = 0; i < plan.size(); ++i) {
    if (plan.finished(i)) {
      ++already_finished;
    } else {
      pending.push_back(i);
    }
  }
  return pending;
}

void ExecutionSummary::count(int status) {
  ++ran;
  if (status == 0) {
    ++ok;
  } else if (status == 3) {
    ++diverged;
  } else {
    ++failed;
  }
}

int ExecutionSummary::exit_status() const {
  if (interrupted) return 130;
  return failed > 0 ? 1 : 0;
}

std::string ExecutionSummary::describe() const {
  return fmt::format("{} ran: {} ok, {} diverged, {} failed; {} were already finished{}", ran, ok,
                     diverged, failed, already_finished, interrupted ? "; interrupted" : "");
}

}  // namespace guidedrl
