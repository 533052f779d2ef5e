#pragma once

#include "core/config.h"

namespace guidedrl {

// The top-level sections of an experiment config. Commands that use only some of them accept the
// others, so one config serves `simulate`, `run` and `sweep`.
void accept_run_sections(ConfigReader& top);

// The first place where two configs differ, as "train.episodes = 3 there, 5 here" ("absent" for
// a missing key), for the messages that refuse to resume a changed run or sweep.
std::string first_difference(const Json& there, const Json& here);

// The document as run (defaults filled) with a `guidedrl` block: version, git revision and
// library versions, so a results directory says what produced it.
Json resolved_config(const ConfigDocument& doc);

// Loads RUN_DIR/config.json so that its relative paths resolve as in the original config file.
ConfigDocument load_run_config(const std::string& run_directory);

}  // namespace guidedrl
