#include "experiments/sweep/local_executor.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

#include "core/interrupt.h"
#include "core/progress.h"

extern char** environ;

namespace guidedrl {

namespace {

struct Child {
  size_t index;
  std::chrono::steady_clock::time_point start;
};

pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // Its own process group: a Ctrl-C reaches only the executor, which forwards one SIGTERM (a
  // second signal would make the run exit without saving).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  return error == 0 ? pid : -1;
}

// The last non-empty line of a log: what a failed run said about why.
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \r\t") != std::string::npos) last = line;
  }
  return last.size() > 300 ? last.substr(0, 300) : last;
}

int exit_status_of(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

}  // namespace

ExecutionSummary run_processes(const SweepPlan& plan, int jobs) {
  install_interrupt_handlers();
  ExecutionSummary summary;
  const std::vector<size_t> pending = summary.select_unfinished(plan);
  Progress progress("sweep " + plan.directory(), static_cast<long>(pending.size()), 60.0);
  std::map<pid_t, Child> running;
  size_t next = 0, done = 0;
  bool stopping = false;
  while (next < pending.size() || !running.empty()) {
    if (interrupt_requested() && !stopping) {
      stopping = true;
      summary.interrupted = true;
      for (const auto& [pid, child] : running) kill(pid, SIGTERM);
    }
    if (stopping && running.empty()) break;
    while (!stopping && next < pending.size() && static_cast<int>(running.size()) < jobs) {
      const size_t index = pending[next++];
      const pid_t pid = spawn(plan.command(index), plan.log_path(index));
      if (pid < 0) {
        record_outcome(plan, index, {127, 0.0, "could not start " + plan.command(index)[0]});
        summary.count(127);
        ++done;
        continue;
      }
      running[pid] = {index, std::chrono::steady_clock::now()};
    }
    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Child child = it->second;
    running.erase(it);
    RunOutcome outcome;
    outcome.exit_status = exit_status_of(wait_status);
    // A point this sweep stopped while it started up died of the SIGTERM before its handler was
    // installed: interrupted all the same. A SIGTERM from elsewhere is a failure.
    if (stopping && outcome.exit_status == 128 + SIGTERM) outcome.exit_status = 130;
    outcome.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - child.start).count();
    // A point killed after writing its result has that result.
    outcome.exit_status = plan.result_status(child.index).value_or(outcome.exit_status);
    if (outcome.exit_status != 0) outcome.message = last_line(plan.log_path(child.index));
    record_outcome(plan, child.index, outcome);
    write_status_table(plan);
    ++done;
    if (outcome.interrupted()) continue;  // stopped by us: neither a result nor a failure
    summary.count(outcome.exit_status);
    progress.update(static_cast<long>(done),
                    fmt::format("{} running, {} failed", running.size(), summary.failed));
  }
  progress.finish();
  write_status_table(plan);
  return summary;
}

}  // namespace guidedrl
