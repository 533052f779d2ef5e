#include "experiments/run_options.h"

#include <fmt/format.h>

#include <filesystem>
#include <limits>

#include "core/error.h"

namespace guidedrl {

namespace {

// A readable default name for a record block: builtin name, file stem, or generator + seed.
std::string record_name(const Json& ground_motion, size_t index) {
  const std::string path = ground_motion.value("path", "");
  if (path.rfind("builtin:", 0) == 0) return path.substr(8);
  if (!path.empty()) return std::filesystem::path(path).stem().string();
  return fmt::format("{}_{}", ground_motion.value("type", "record"), index);
}

}  // namespace

TrainOptions TrainOptions::from_config(ConfigReader& block) {
  TrainOptions o;
  o.episodes = static_cast<int>(block.integer("episodes", o.episodes, Range::at_least(1)));
  o.learning_starts =
      block.integer("learning_starts", o.learning_starts, Range::exact_non_negative());
  o.updates_per_step = static_cast<int>(
      block.integer("updates_per_step", o.updates_per_step, Range::non_negative()));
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
  std::vector<EvalRecord> records;
  for (size_t i = 0; i < list.size(); ++i) {
    Json entry = list[i];
    if (!entry.is_object()) block.fail(key, fmt::format("item {} is not a JSON object", i));
    EvalRecord record;
    if (entry.contains("steps")) {
      // An int here; the env that runs the record bounds it further (as env.steps).
      const Json& steps = entry["steps"];
      if (!steps.is_number_integer() || steps.get<long long>() < 1 ||
          steps.get<long long>() > std::numeric_limits<int>::max()) {
        block.fail(key, fmt::format("item {}: steps = {}: expected an integer from 1 to {}", i,
                                    steps.dump(), std::numeric_limits<int>::max()));
      }
      record.steps = entry["steps"].get<int>();
      entry.erase("steps");
    }
    record.name = entry.contains("name") && entry["name"].is_string()
                      ? entry["name"].get<std::string>()
                      : record_name(entry, i);
    entry.erase("name");
    record.ground_motion = entry;
    record.path = fmt::format("{}.{}", block.key_path(key), i);
    for (const auto& other : records) {
      if (other.name == record.name) {
        block.fail(key,
                   fmt::format("two records are named \"{}\"; give one a \"name\"", record.name));
      }
    }
    records.push_back(std::move(record));
  }
  return records;
}

EvalOptions EvalOptions::from_config(ConfigReader& block, const Json& training_ground_motion) {
  EvalOptions o;
  o.every = static_cast<int>(block.integer("every", o.every, Range::at_least(1)));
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
