// guidedrl: the command line. Subcommands register themselves (experiments/cli/*.cpp).
#include <ATen/Parallel.h>
#include <malloc.h>

#include <cstdio>
#include <map>

#include "core/error.h"
#include "experiments/cli/command.h"
#include "policies/networks/dense_kernels.h"

namespace {

// glibc returns and re-maps the 256 KiB activation buffers of every update unless told to keep
// them; fixed thresholds make updates 1.4-2.7x faster.
void tune_allocator() {
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TOP_PAD, 16 * 1024 * 1024);
}

}  // namespace

int main(int argc, char** argv) {
  tune_allocator();

  CLI::App app{"guidedrl: safe, prior-guided reinforcement learning for vibration control"};
  app.require_subcommand(1);
  // One thread per process by default: parallelism comes from running processes side by side.
  int threads = 1;
  app.add_option("--threads", threads,
                 "threads of this process's matrix products (default 1; sweeps run their points "
                 "as one-thread processes)")
      ->check(CLI::Range(1, 256));
  guidedrl::CommonOptions common;
  std::map<std::string, CLI::App*> parents;
  std::function<int()> action;
  for (const auto& spec : guidedrl::CommandRegistry::instance().commands()) {
    CLI::App* parent = &app;
    if (!spec.parent.empty()) {
      auto& slot = parents[spec.parent];
      if (slot == nullptr) {
        slot = app.add_subcommand(spec.parent, spec.parent + " subcommands");
        slot->require_subcommand(1);
      }
      parent = slot;
    }
    CLI::App* sub = parent->add_subcommand(spec.name, spec.help);
    if (spec.reads_config) {
      sub->add_option("--set", common.overrides,
                      "override a config value: path.to.key=JSON (repeatable)");
    }
    auto run = spec.configure(*sub, common);
    sub->callback([&action, run] { action = run; });
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  at::set_num_threads(threads);
  try {
    guidedrl::dense::gemm_kernel_name();  // a bad GUIDEDRL_GEMM fails here, before any work
    return action ? action() : 0;
  } catch (const guidedrl::InputError& e) {
    std::fprintf(stderr, "guidedrl: error: %s\n", e.what());
    return 2;
  } catch (const guidedrl::DivergenceError& e) {
    std::fprintf(stderr, "guidedrl: diverged: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "guidedrl: internal error: %s\n", e.what());
    return 1;
  }
}
