#pragma once

// A training config small enough for tests: 100-step episodes, 16-unit networks, built-in records.
#include <filesystem>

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

// Summary without its wall-clock fields (wall_seconds, timing): what must be identical between
// equivalent runs.
inline Json deterministic_part(Json summary) {
  summary.erase("wall_seconds");
  summary.erase("timing");
  return summary;
}

// Runs `config` straight, and again with a SIGTERM after its second episode and --resume: the two
// summaries must be the same. Returns the summary. The runs are long enough that the
// signal lands well before the end, however fast the updates get (kInterruptedRunEpisodes).
constexpr int kInterruptedRunEpisodes = 24;

inline Json check_interrupted_run_resumes_exactly(const Json& config_json) {
  TempDir dir;
  write_text(dir.file("config.json"), config_json.dump());
  const std::string config = dir.file("config.json");

  const CommandResult straight = run_guidedrl("run " + config + " --out " + dir.file("straight"));
  REQUIRE(straight.status == 0);

  // Start, wait for the second episode's row, check there is no summary yet, then SIGTERM.
  const std::string run = dir.file("interrupted");
  const std::string script =
      std::string(GUIDEDRL_BINARY) + " run " + config + " --out " + run +
      " >/dev/null 2>&1 & pid=$!; " + "while [ \"$(wc -l < " + run +
      "/progress.csv 2>/dev/null || echo 0)\" -lt 3 ]; do sleep 0.02; done; " + "if [ -e " + run +
      "/summary.json ]; then echo early; fi; " + "kill -TERM $pid; wait $pid; echo $?";
  const std::string output = shell_output(script);
  CHECK(output.find("early") == std::string::npos);
  CHECK(output == "130\n");
  const Json interrupted = read_json(run + "/summary.json");
  CHECK(interrupted["status"] == "interrupted");
  REQUIRE(interrupted["training"]["episodes"].get<int>() < kInterruptedRunEpisodes);
  CHECK(std::filesystem::exists(run + "/checkpoints/last/trainer.json"));

  const CommandResult resumed = run_guidedrl("run " + config + " --out " + run + " --resume");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK(deterministic_part(read_json(run + "/summary.json")) ==
        deterministic_part(read_json(dir.file("straight/summary.json"))));
  CHECK(line_count(read_text(run + "/progress.csv")) == kInterruptedRunEpisodes + 1);
  return read_json(dir.file("straight/summary.json"));
}

}  // namespace guidedrl::testing
