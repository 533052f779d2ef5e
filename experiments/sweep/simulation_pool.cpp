#include "experiments/sweep/simulation_pool.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/progress.h"
#include "experiments/simulation.h"

namespace guidedrl {

namespace {

RunOutcome simulate_point(const SweepPlan& plan, size_t index) {
  const auto start = std::chrono::steady_clock::now();
  RunOutcome outcome;
  try {
    const std::string dir = plan.run_directory(index);
    const SimulationOutcome result =
        simulate_config(load_config(dir + "/config.json"), dir, plan.spec().timeseries);
    outcome.exit_status = result.diverged ? 3 : 0;
    outcome.message = result.reason;
  } catch (const InputError& e) {
    outcome = {2, 0.0, e.what()};
  } catch (const std::exception& e) {
    outcome = {1, 0.0, e.what()};
  }
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace

ExecutionSummary run_simulations(const SweepPlan& plan, int threads) {
  install_interrupt_handlers();
  ExecutionSummary summary;
  const std::vector<size_t> pending = summary.select_unfinished(plan);
  std::atomic<size_t> next{0}, done{0};
  std::mutex mutex;  // guards summary
  auto work = [&] {
    for (size_t k; !interrupt_requested() && (k = next++) < pending.size();) {
      const RunOutcome outcome = simulate_point(plan, pending[k]);
      record_outcome(plan, pending[k], outcome);
      std::lock_guard<std::mutex> lock(mutex);
      summary.count(outcome.exit_status);
      ++done;
    }
  };
  Progress progress("simulate " + plan.directory(), static_cast<long>(pending.size()), 30.0);
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(work);
  while (done < pending.size() && !interrupt_requested()) {
    progress.update(static_cast<long>(done.load()));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& thread : pool) thread.join();
  progress.update(static_cast<long>(done.load()));
  progress.finish();
  summary.interrupted = interrupt_requested() && done < pending.size();
  write_status_table(plan);
  return summary;
}

}  // namespace guidedrl
