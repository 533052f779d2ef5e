#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/registry.h"

namespace guidedrl {

// Options every subcommand accepts.
struct CommonOptions {
  std::vector<std::string> overrides;  // --set path.to.key=JSON, applied in order
};

// Loads CONFIG and applies the --set overrides.
ConfigDocument load_with_overrides(const std::string& file, const CommonOptions& common);

// A flag's check: an integer from `min` to `max` ("--count 0: expected an integer from 1 to ...").
CLI::Validator integer_in(long long min, long long max);
// A flag's check: a finite number in (0, max].
CLI::Validator positive_up_to(double max);

// One `guidedrl` subcommand. `configure` declares its flags on `app` and returns the action run
// when it is chosen (its exit status). `parent` nests it ("bench" for `guidedrl bench env`).
struct CommandSpec {
  std::string parent;
  std::string name;
  std::string help;
  std::function<std::function<int()>(CLI::App& app, const CommonOptions& common)> configure;
  bool reads_config = true;  // takes --set (a command without a config must not ignore it)
};

class CommandRegistry {
 public:
  static CommandRegistry& instance();
  bool add(CommandSpec spec);
  const std::vector<CommandSpec>& commands() const { return commands_; }

 private:
  std::vector<CommandSpec> commands_;
};

#define GUIDEDRL_REGISTER_COMMAND(...)                                              \
  static const bool GUIDEDRL_CONCAT(guidedrl_command_, __LINE__) [[maybe_unused]] = \
      ::guidedrl::CommandRegistry::instance().add(::guidedrl::CommandSpec{__VA_ARGS__})

}  // namespace guidedrl
