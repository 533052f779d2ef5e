// guidedrl: the command line. Subcommands register themselves (experiments/cli/*.cpp).
#include <ATen/Parallel.h>
#include <fmt/format.h>
#include <malloc.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <new>
#include <string>

#include "core/config.h"
#include "core/error.h"
#include "experiments/cli/command.h"
#include "policies/fused/kernels/dense_kernels.h"

namespace {

// glibc returns and re-maps the 256 KiB activation buffers of every update unless told to keep
// them; fixed thresholds make updates 1.4-2.7x faster.
void tune_allocator() {
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TOP_PAD, 16 * 1024 * 1024);
}

// One line for a command-line error: CLI11's message, and for a word that is no command (which
// CLI11 reports as "A subcommand is required") the commands there are.
std::string parse_message(const CLI::App& app, const CLI::ParseError& e) {
  const CLI::App* level = &app;
  while (true) {
    const auto chosen = level->get_subcommands();
    if (chosen.empty()) break;
    level = chosen.front();
  }
  const auto remaining = level->remaining();
  const bool missing_command = level->get_require_subcommand_min() > 0;
  // CLI11 quotes the argument it refuses: at most a few lines' worth of it is echoed.
  if (!missing_command || remaining.empty()) return guidedrl::excerpt(e.what(), 240);
  const std::string word = guidedrl::excerpt(remaining.front());
  if (word.rfind("-", 0) == 0) return "\"" + word + "\": unknown option";
  std::vector<std::string> names;
  for (const CLI::App* sub : level->get_subcommands([](const CLI::App*) { return true; })) {
    names.push_back(sub->get_name());
  }
  return fmt::format("\"{}\": no such command; commands: {}", word, fmt::join(names, ", "));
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
      ->check(guidedrl::integer_in(1, 256));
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
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "guidedrl: error: %s (see --help)\n", parse_message(app, e).c_str());
    return 2;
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
  } catch (const std::filesystem::filesystem_error& e) {  // an unusable path the user gave
    std::fprintf(stderr, "guidedrl: error: %s: %s\n", e.path1().c_str(),
                 e.code().message().c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "guidedrl: error: out of memory (is a size in the config too large?)\n");
    return 2;
  } catch (const std::exception& e) {
    // LibTorch appends a stack trace to its messages: the first line says what happened.
    const std::string what = e.what();
    std::fprintf(stderr, "guidedrl: internal error: %s\n", what.substr(0, what.find('\n')).c_str());
    return 1;
  }
}
