#pragma once

// A training config small enough for tests: 100-step episodes, 16-unit networks, built-in records.
#include "test_support.h"

namespace guidedrl::testing {

inline Json tiny_config(int episodes) {
  return {
      {"seed", 3},
      {"env",
       {{"type", "duffing"},
        {"steps", 100},
        {"ground_motion",
         {{"type", "record"}, {"path", "builtin:paper_like_train"}, {"interpolation", "hold"}}}}},
      {"prior",
       {{"type", "lqr"},
        {"alpha", 0.5},
        {"assumed_model", {{"mass", 1.6}, {"damping", -0.5}, {"stiffness", 181.0}}}}},
      {"agent",
       {{"type", "lac"},
        {"batch_size", 16},
        {"actor", {{"widths", {16, 16}}}},
        {"critic", {{"widths", {16, 16}}}}}},
      {"train", {{"episodes", episodes}, {"learning_starts", 50}, {"checkpoint_every", 2}}},
      {"eval", {{"every", 2}}},
      {"test",
       {{"records",
         {{{"name", "test"},
           {"type", "record"},
           {"path", "builtin:paper_like_test"},
           {"interpolation", "hold"}}}}}}};
}

// Runs `config` in DIR/run, expects exit status 3 and status "diverged", and returns the summary.
inline Json diverged_run_summary(const TempDir& dir, const Json& config) {
  write_text(dir.file("config.json"), config.dump());
  const CommandResult r =
      run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
  CHECK(r.status == 3);
  const Json summary = read_json(dir.file("run/summary.json"));
  CHECK(summary["status"] == "diverged");
  return summary;
}

}  // namespace guidedrl::testing
