#include "experiments/run_options.h"

#include <fmt/format.h>

#include <filesystem>
#include <memory>

namespace guidedrl {

namespace {

// A run of a million episodes is weeks of training at the quickstart's 1000 steps each; an
// evaluation period beyond it is never reached.
constexpr double kMaxEpisodes = 1e6;
// Gradient updates per env step: far beyond the ratios in use (1 to 20), each is a full update.
constexpr double kMaxUpdatesPerStep = 1000;

// The string at `key` of a block not read yet, or `fallback` when it holds none (its reader
// reports a value of the wrong type).
std::string string_or(const Json& block, const std::string& key, const std::string& fallback) {
  const auto it = block.find(key);
  return it != block.end() && it->is_string() ? it->get<std::string>() : fallback;
}

// A readable default name for a record block: builtin name, file stem, or generator + seed.
std::string record_name(const Json& ground_motion, size_t index) {
  const std::string path = string_or(ground_motion, "path", "");
  if (path.rfind("builtin:", 0) == 0) return path.substr(8);
  if (!path.empty()) return std::filesystem::path(path).stem().string();
  return fmt::format("{}_{}", string_or(ground_motion, "type", "record"), index);
}

}  // namespace

TrainOptions TrainOptions::from_config(ConfigReader& block) {
  TrainOptions o;
  o.episodes =
      static_cast<int>(block.integer("episodes", o.episodes, Range::closed(1, kMaxEpisodes)));
  o.learning_starts =
      block.integer("learning_starts", o.learning_starts, Range::exact_non_negative());
  o.updates_per_step = static_cast<int>(
      block.integer("updates_per_step", o.updates_per_step, Range::closed(0, kMaxUpdatesPerStep)));
  o.store = block.string("store", o.store, {"step", "episode_end"});
  o.checkpoint_every =
      static_cast<int>(block.integer("checkpoint_every", o.checkpoint_every, Range::at_least(1)));
  if (block.has("inject_nan_at_step")) {
    o.inject_nan_at_step =
        block.integer("inject_nan_at_step", std::nullopt, Range::closed(1, 9007199254740992.0));
  } else {
    block.accept("inject_nan_at_step");
  }
  block.done();
  return o;
}

std::vector<EvalRecord> read_eval_records(ConfigReader& block, const std::string& key) {
  Json& list = block.raw(key);
  if (!list.is_array() || list.empty()) {
    block.fail(key,
               "expected a non-empty list of ground-motion blocks, e.g. "
               "[{\"type\": \"record\", \"path\": \"test.csv\"}]");
  }
  const auto origin = std::make_shared<const ConfigOrigin>(block.origin());
  std::vector<EvalRecord> records;
  for (size_t i = 0; i < list.size(); ++i) {
    Json entry = list[i];
    EvalRecord record;
    record.path = fmt::format("{}.{}", block.key_path(key), i);
    ConfigReader item(&entry, record.path, origin);  // refuses an item that is not an object
    if (entry.contains("steps")) {
      record.steps = entry["steps"];
      entry.erase("steps");
    }
    record.name = item.string("name", record_name(entry, i));
    if (record.name.empty() || record.name == "." || record.name == ".." ||
        record.name.find('/') != std::string::npos) {
      item.fail("name", "expected a directory name (not empty, no \"/\", not . or ..)");
    }
    for (const auto& other : records) {
      if (other.name == record.name) {
        item.fail("name", fmt::format("another record ({}) has this name; give one a \"name\"",
                                      other.path));
      }
    }
    entry.erase("name");
    record.ground_motion = entry;
    records.push_back(std::move(record));
  }
  return records;
}

EvalOptions EvalOptions::from_config(ConfigReader& block, const Json& training_ground_motion) {
  EvalOptions o;
  o.every = static_cast<int>(block.integer("every", o.every, Range::closed(1, kMaxEpisodes)));
  if (block.has("records")) {
    o.records = read_eval_records(block, "records");
  } else {
    block.accept("records");
    o.records = {EvalRecord{"train", training_ground_motion, std::nullopt}};
  }
  block.done();
  return o;
}

TestOptions TestOptions::from_config(ConfigReader& block, const EvalOptions& eval,
                                     const Json& run_prior) {
  TestOptions o;
  if (block.has("records")) {
    o.records = read_eval_records(block, "records");
  } else {
    block.accept("records");
    o.records = eval.records;
  }
  if (block.has("lqr_baseline")) {
    o.lqr_baseline = block.raw("lqr_baseline");
    o.lqr_baseline_path = block.key_path("lqr_baseline");
  } else {
    block.accept("lqr_baseline");
    if (run_prior.value("type", "zero") != "zero") o.lqr_baseline = run_prior;
  }
  if (o.lqr_baseline) {
    if (!o.lqr_baseline->is_object()) block.fail("lqr_baseline", "expected a prior block");
    (*o.lqr_baseline)["alpha"] = 1.0;
  }
  block.done();
  return o;
}

}  // namespace guidedrl
