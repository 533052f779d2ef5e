#pragma once

// Helpers for tests that stop guidedrl from outside: a run in the background to kill at a chosen
// moment, and a command with a time limit.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "test_support.h"

namespace guidedrl::testing {

// `guidedrl ARGS` (quoted as needed) started through the shell in the background, with optional
// environment assignments prefixed ("VAR=value "), its output in `log`.
class BackgroundRun {
 public:
  BackgroundRun(const std::string& args, const std::string& log,
                const std::string& environment = "") {
    const std::string command =
        "exec env " + environment + " " + GUIDEDRL_BINARY + " " + args + " >" + log + " 2>&1";
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  BackgroundRun(const BackgroundRun&) = delete;
  BackgroundRun& operator=(const BackgroundRun&) = delete;
  ~BackgroundRun() {
    if (status_ < 0) kill_now();
  }

  pid_t pid() const { return pid_; }
  // SIGKILL, then the exit status the shell would report (128 + 9 for a killed process).
  int kill_now() {
    ::kill(pid_, SIGKILL);
    return wait();
  }
  // Waits for the process to end; its exit status (128 + N for a signal N).
  int wait() {
    if (status_ >= 0) return status_;
    int raw = 0;
    ::waitpid(pid_, &raw, 0);
    status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

// Polls `condition` every 5 ms for at most `seconds`; whether it came true.
template <typename Condition>
bool wait_until(Condition condition, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

// run_guidedrl with a time limit: a process still running after `seconds` is killed, and the
// result's status is then 137.
inline CommandResult run_guidedrl_within(double seconds, const std::string& args,
                                         const std::string& environment = "") {
  return run_guidedrl(args, environment + " timeout -s KILL " + std::to_string(seconds));
}

}  // namespace guidedrl::testing
