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

// A finished 2-episode tiny run in DIR/run (its config in DIR/config.json) whose summary then
// says "interrupted", as if stopped after its last checkpoint: --resume loads its checkpoints and
// logs again. Returns DIR/run.
inline std::string interrupted_tiny_run(const TempDir& dir) {
  write_text(dir.file("config.json"), tiny_config(2).dump());
  const std::string run = dir.file("run");
  REQUIRE(run_guidedrl("run " + dir.file("config.json") + " --out " + run).status == 0);
  Json summary = read_json(run + "/summary.json");
  summary["status"] = "interrupted";
  write_text(run + "/summary.json", summary.dump());
  return run;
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
