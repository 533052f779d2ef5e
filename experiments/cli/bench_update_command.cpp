// guidedrl bench update: the time of one agent update against the GEMM-rate floor of its
// arithmetic (at the rate of the product the network passes use; where the agent counts its
// operations), and of one batch-1 action, on `guidedrl --threads` threads (1 by default), with the
// agent's default (paper) sizes. Any registered agent; `--set agent.backend=autograd` times LAC's
// and SAC's autograd updates.
#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "core/agent.h"
#include "experiments/cli/command.h"
#include "policies/fused/kernels/dense_kernels.h"

namespace guidedrl {

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

double elapsed_seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

using Product = std::function<void(const torch::Tensor&, const torch::Tensor&, torch::Tensor&)>;

// The time of a 256³ matrix product c = a b, sampled in rounds.
class GemmTimer {
 public:
  explicit GemmTimer(Product product)
      : product_(std::move(product)),
        a_(torch::randn({256, 256})),
        b_(torch::randn({256, 256})),
        c_(torch::empty({256, 256})) {
    time(20, false);  // packing buffers, page faults
  }
  // Runs `products` products, and keeps their mean time as a sample when `sample`.
  void time(int products, bool sample = true) {
    const auto start = Clock::now();
    for (int i = 0; i < products; ++i) product_(a_, b_, c_);
    if (sample) samples_.push_back(elapsed_seconds(start) / products);
  }
  // The median rate [GFLOP/s].
  double gflops() const { return 2.0 * 256 * 256 * 256 / median(samples_) / 1e9; }

 private:
  Product product_;
  torch::Tensor a_, b_, c_;
  std::vector<double> samples_;
};

// The product the passes call (dense::gemm), the floor's reference.
void pass_product(const torch::Tensor& a, const torch::Tensor& b, torch::Tensor& c) {
  dense::gemm(false, false, 256, 256, 256, a.data_ptr<float>(), 256, b.data_ptr<float>(), 256,
              false, c.data_ptr<float>(), 256);
}

// LibTorch's own product (OpenBLAS), for comparison with other programs on the machine.
void torch_product(const torch::Tensor& a, const torch::Tensor& b, torch::Tensor& c) {
  at::mm_out(c, a, b);
}

// LibTorch's product rate, measured on its own after the updates [GFLOP/s].
double torch_gemm_gflops() {
  GemmTimer timer(torch_product);
  for (int r = 0; r < 30; ++r) timer.time(20);
  return timer.gflops();
}

// Timed updates between two samples of the floor's product rate.
constexpr int kUpdatesPerRound = 8;

struct BenchUpdateArguments {
  std::string agent = "lac";
  int observation_dim = 16;  // the paper's guided observation
  int updates = 200;
  int warmup = 5;
};

int bench_update(const BenchUpdateArguments& args, const CommonOptions& common) {
  ConfigDocument doc;
  doc.root = {{"agent", {{"type", args.agent}}}};
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"bench update", ""});
  apply_overrides(doc, common.overrides);
  ConfigReader block = doc.reader("agent");
  const AgentSpec spec{args.observation_dim, 1, 0};
  std::unique_ptr<Agent> agent = make_agent(block, spec);
  const Json agent_config = doc.root["agent"];  // every default filled in by the agent's reader

  // Random transitions, until the agent has more than it needs for an update: at least 2000, and
  // four batches where it samples a batch without replacement. An agent that consumes what it
  // stored (an on-policy rollout) gets more whenever it wants none.
  auto generator = at::make_generator<at::CPUGeneratorImpl>(1);
  const int64_t transitions = std::max<int64_t>(4 * agent->minimum_transitions(), 2000);
  std::vector<float> action(1);
  int64_t observed = 0;
  const auto observe_random = [&] {
    const torch::Tensor obs = torch::randn({args.observation_dim}, generator);
    const torch::Tensor next = torch::randn({args.observation_dim}, generator);
    agent->act(obs.data_ptr<float>(), false, action.data());
    const double cost = obs.abs().mean().item<double>();
    agent->observe({obs.data_ptr<float>(), action.data(), -cost, cost, next.data_ptr<float>(),
                    false, ++observed % 1000 == 0, true});
  };
  const UpdateSchedule schedule{0, 1};
  const auto update = [&] {
    while (agent->updates_due(schedule) == 0) observe_random();
    agent->update();
  };
  while (observed < transitions) observe_random();

  for (int i = 0; i < args.warmup; ++i) update();
  // Updates and the floor's product alternate in short rounds, so that both are timed under the
  // same machine conditions: on a shared VM the speed drifts within seconds. Each round starts
  // with an untimed call of its own, so that neither is timed on caches the other one filled.
  GemmTimer pass_gemm(pass_product);
  std::vector<double> update_ms;
  while (static_cast<int>(update_ms.size()) < args.updates) {
    update();
    for (int i = 0; i < kUpdatesPerRound && static_cast<int>(update_ms.size()) < args.updates;
         ++i) {
      while (agent->updates_due(schedule) == 0) observe_random();
      const auto start = Clock::now();
      agent->update();
      update_ms.push_back(1e3 * elapsed_seconds(start));
    }
    pass_gemm.time(1, false);
    pass_gemm.time(20);
  }

  const torch::Tensor obs = torch::randn({args.observation_dim}, generator);
  // Median per-call time of 20 rounds of 1000 batch-1 actions.
  const auto time_actions = [&](bool deterministic) {
    std::vector<double> us;
    for (int r = 0; r < 20; ++r) {
      const auto start = Clock::now();
      for (int i = 0; i < 1000; ++i)
        agent->act(obs.data_ptr<float>(), deterministic, action.data());
      us.push_back(1e6 * elapsed_seconds(start) / 1000);
    }
    return median(us);
  };
  const double action_us = time_actions(false);
  const double action_deterministic_us = time_actions(true);

  const double gflops = pass_gemm.gflops();
  const double update_median = median(update_ms);
  const std::optional<double> flops = agent->update_flops();
  // null where the agent does not count its operations
  const auto where_counted = [&](double per_flop) {
    return flops ? Json(*flops * per_flop) : Json(nullptr);
  };
  const Json floor_ms = where_counted(1e3 / 1e9 / gflops);
  const Json report = {
      {"agent", args.agent},
      {"backend", agent->backend()},
      {"agent_config", agent_config},
      {"observation_dim", args.observation_dim},
      {"update_ms", update_median},
      {"update_ms_min", *std::min_element(update_ms.begin(), update_ms.end())},
      {"gflop_per_update", where_counted(1e-9)},
      {"flop_count",
       "2*in*out per linear layer and sample forward; x1 without graph, x3 where weight "
       "gradients are computed, x2 through frozen critics (input gradients only)"},
      {"gemm_kernel", dense::gemm_kernel_name()},
      {"gemm_gflops", gflops},
      {"torch_gemm_gflops", torch_gemm_gflops()},
      {"floor_ms", floor_ms},
      {"efficiency", where_counted(1e3 / 1e9 / gflops / update_median)},
      {"action_us", action_us},
      {"action_deterministic_us", action_deterministic_us},
      {"threads", at::get_num_threads()}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "bench", "update", "agent update time vs the GEMM-rate floor, and batch-1 action time (JSON)",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto args = std::make_shared<BenchUpdateArguments>();
      app.add_option("--agent", args->agent, "a registered agent type (lac, sac, ...)");
      app.add_option("--observation-dim", args->observation_dim,
                     "observation size (16: guided paper plant, 12: unguided)")
          ->check(integer_in(1, 4096));
      app.add_option("--updates", args->updates, "timed updates")->check(integer_in(1, 1000000));
      app.add_option("--warmup", args->warmup, "untimed updates first")
          ->check(integer_in(0, 1000000));
      return [args, &common] { return bench_update(*args, common); };
    });

}  // namespace guidedrl
