// `guidedrl sweep` and `guidedrl report` end to end: the files of an expanded sweep, row counts,
// an in-process simulate sweep, and SIGTERM halfway then --resume running only what is missing.
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>

#include "experiments/sweep/run_outcomes.h"
#include "experiments/sweep/sweep_report.h"
#include "experiments/trainer.h"
#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

// 2 axes x 2 seeds = 8 tiny training runs.
Json tiny_sweep() {
  Json config = tiny_config(3);
  config["sweep"] = {
      {"axes",
       {{"prior.alpha", {0.25, 0.5}}, {"agent.action_scale", {1.0, 2.0}}, {"seed", {0, 1}}}}};
  return config;
}

// results.csv without its wall-clock columns (wall_seconds, timing.*): what must match between
// equivalent sweeps.
std::string deterministic_results(const std::string& path) {
  std::istringstream in(read_text(path));
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (keep.empty()) {
      for (const auto& c : cells) {
        keep.push_back(c.find("wall_seconds") == std::string::npos && c.rfind("timing.", 0) != 0);
      }
    }
    for (size_t i = 0; i < cells.size() && i < keep.size(); ++i) {
      if (keep[i]) out += cells[i] + ",";
    }
    out += "\n";
  }
  return out;
}

}  // namespace

TEST_CASE("a training sweep writes its plan, runs every point and reports per group") {
  TempDir dir;
  write_text(dir.file("sweep.json"), tiny_sweep().dump());
  const CommandResult r =
      run_guidedrl("sweep " + dir.file("sweep.json") + " --out " + dir.file("s") + " -j 2");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const std::string s = dir.file("s");
  CHECK(line_count(read_text(s + "/index.csv")) == 9);
  CHECK(line_count(read_text(s + "/commands.txt")) == 8);
  CHECK(line_count(read_text(s + "/results.csv")) == 9);
  CHECK(line_count(read_text(s + "/table.csv")) == 5);  // 2 alphas x 2 scales
  const std::string table = read_text(s + "/table.md");
  CHECK(line_count(table) >= 8);
  CHECK_THAT(table, Catch::Contains("| agent.action_scale | prior.alpha | runs | ok |"));
  CHECK_THAT(read_text(s + "/index.csv"),
             Catch::StartsWith("id,agent.action_scale,prior.alpha,seed\n000,1.0,0.25,0\n"));
  for (const char* id : {"000", "007"}) {
    const Json summary = read_json(s + "/runs/" + id + "/summary.json");
    CHECK(summary["status"] == "ok");
  }
  // Axes vary in the order of their paths, the last fastest: point 5 is (2.0, 0.25, seed 1).
  const Json config = read_json(s + "/runs/005/config.json");
  CHECK(config["prior"]["alpha"] == 0.25);
  CHECK(config["agent"]["action_scale"] == 2.0);
  CHECK(config["seed"] == 1);

  // A second sweep into the same directory needs --resume; with it there is nothing left to run.
  const CommandResult again = run_guidedrl("sweep " + dir.file("sweep.json") + " --out " + s);
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("use --resume"));
  const CommandResult resumed =
      run_guidedrl("sweep " + dir.file("sweep.json") + " --out " + s + " --resume");
  CHECK(resumed.status == 0);
  CHECK_THAT(resumed.out, Catch::Contains("0 ran") && Catch::Contains("8 were already finished"));

  // A changed sweep cannot resume into it.
  const CommandResult changed = run_guidedrl("sweep " + dir.file("sweep.json") + " --out " + s +
                                             " --resume --set train.episodes=4");
  CHECK(changed.status == 2);
  CHECK_THAT(changed.err, Catch::Contains("the sweep differs"));
}

TEST_CASE("SIGTERM stops a sweep, and --resume runs only the missing points to the same results") {
  TempDir dir;
  write_text(dir.file("sweep.json"), tiny_sweep().dump());
  const std::string config = dir.file("sweep.json");
  REQUIRE(run_guidedrl("sweep " + config + " --out " + dir.file("straight") + " -j 2").status == 0);

  // One at a time; stop once three points have finished.
  const std::string s = dir.file("interrupted");
  const std::string script =
      std::string(GUIDEDRL_BINARY) + " sweep " + config + " --out " + s +
      " -j 1 >/dev/null 2>&1 & pid=$!; "
      "while [ \"$(ls " +
      s +
      "/runs/*/summary.json 2>/dev/null | wc -l)\" -lt 3 ]; do sleep 0.05; done; "
      "kill -TERM $pid; wait $pid; echo $?";
  const std::string output = shell_output(script);
  CHECK(output == "130\n");
  std::vector<std::string> finished;
  for (int i = 0; i < 8; ++i) {
    const std::string summary = s + "/runs/00" + std::to_string(i) + "/summary.json";
    if (std::filesystem::exists(summary) && read_json(summary)["status"] == "ok") {
      finished.push_back("00" + std::to_string(i));
    }
  }
  REQUIRE(finished.size() >= 3);
  REQUIRE(finished.size() < 8);
  const auto stamp = std::filesystem::last_write_time(s + "/runs/" + finished[0] + "/summary.json");

  const CommandResult resumed = run_guidedrl("sweep " + config + " --out " + s + " --resume -j 2");
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK_THAT(resumed.out,
             Catch::Contains(std::to_string(8 - finished.size()) + " ran") &&
                 Catch::Contains(std::to_string(finished.size()) + " were already finished"));
  CHECK(std::filesystem::last_write_time(s + "/runs/" + finished[0] + "/summary.json") == stamp);
  CHECK(deterministic_results(s + "/results.csv") ==
        deterministic_results(dir.file("straight/results.csv")));
}

TEST_CASE("a simulate sweep runs in-process and reports closed-loop stability per alpha") {
  TempDir dir;
  const Json config = {
      {"env",
       {{"type", "duffing"},
        {"steps", 200},
        {"ground_motion", {{"type", "record"}, {"path", "builtin:paper_like_test"}}}}},
      {"prior",
       {{"type", "lqr"},
        {"alpha", 0.5},
        {"assumed_model", {{"mass", 1.6}, {"damping", -0.5}, {"stiffness", 181.0}}}}},
      {"sweep",
       {{"timeseries", false},
        {"axes",
         {{"prior.alpha", {0.5, 1.0}},
          {"prior.assumed_model",
           {{"random", {{"mass", {"uniform", 0.5, 2.0}}, {"stiffness", {"loguniform", 50, 500}}}},
            {"count", 30},
            {"seed", 1}}}}},
        {"report", {{"group_by", {"prior.alpha"}}}}}}};
  write_text(dir.file("map.json"), config.dump());
  const CommandResult r = run_guidedrl("sweep " + dir.file("map.json") + " --out " + dir.file("m"));
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const std::string m = dir.file("m");
  CHECK(line_count(read_text(m + "/results.csv")) == 61);
  CHECK(line_count(read_text(m + "/table.csv")) == 3);
  CHECK_FALSE(std::filesystem::exists(m + "/runs/000/timeseries.csv"));
  const Json metrics = read_json(m + "/runs/000/metrics.json");
  REQUIRE(metrics["true_closed_loop"]["eigenvalues"].size() == 2);
  CHECK(metrics["true_closed_loop"]["spectral_radius"].get<double>() < 1.0);
  const std::string table = read_text(m + "/table.md");
  CHECK_THAT(table, Catch::Contains("reduces_peak_abs_acceleration") &&
                        Catch::Contains("points make the true closed loop unstable"));
  CHECK_THAT(read_text(m + "/results.csv"), Catch::Contains("mismatch.frequency_error"));

  // A destabilising gain is reported with its eigenvalues.
  Json unstable = config;
  unstable["prior"] = {{"type", "lqr"}, {"alpha", 1.0}, {"gain", {0.0, 250.0}}};
  unstable["sweep"]["axes"] = {{"prior.alpha", {0.5, 1.0}}};
  write_text(dir.file("unstable.json"), unstable.dump());
  const CommandResult u =
      run_guidedrl("sweep " + dir.file("unstable.json") + " --out " + dir.file("u"));
  CHECK(u.status == 0);  // a diverging simulation is a result, not a failure
  CHECK_THAT(read_text(dir.file("u/table.md")),
             Catch::Contains("2 of 2 points make the true closed loop unstable"));
  CHECK(line_count(read_text(dir.file("u/unstable.csv"))) == 3);

  // A report.metrics entry that matches no metric is named, with the nearest name; a point
  // whose response turned NaN (null peaks) reduces nothing.
  Json typo = config;
  typo["sweep"]["axes"] = {{"env.ground_motion.scale", {1.0, 1e200}}};
  typo["sweep"]["report"] = {{"group_by", Json::array()},
                             {"metrics", {"peak_abs_acceleration", "rms_abs_acceleraton"}}};
  write_text(dir.file("typo.json"), typo.dump());
  const CommandResult t =
      run_guidedrl("sweep " + dir.file("typo.json") + " --out " + dir.file("t"));
  CHECK(t.status == 0);
  const std::vector<double> reduces =
      csv_column(dir.file("t/results.csv"), "reduces_rms_abs_acceleration");
  CHECK(reduces == std::vector<double>{1.0, 0.0});
  CHECK_THAT(t.err, Catch::Contains("\"rms_abs_acceleraton\" (did you mean "
                                    "\"rms_abs_acceleration\"?)"));
  CHECK_THAT(t.err, !Catch::Contains("\"peak_abs_acceleration\""));
  CHECK_THAT(read_text(dir.file("t/table.md")),
             Catch::Contains("entries that match no metric: \"rms_abs_acceleraton\""));
}

TEST_CASE(
    "a point the sweep stopped before it could save is unfinished in the report, not failed") {
  TempDir dir;
  write_text(dir.file("s.json"), tiny_sweep().dump());
  REQUIRE(run_guidedrl("sweep " + dir.file("s.json") + " --out " + dir.file("s") + " --dry-run")
              .status == 0);
  const SweepPlan plan = SweepPlan::open(dir.file("s"));
  // As the executor records a point it stopped, also one still starting (no summary.json).
  record_outcome(plan, 0, {130, 0.1, ""});
  record_outcome(plan, 1, {143, 0.1, ""});  // a SIGTERM from elsewhere: a failure
  write_report(plan);
  // results.csv rows are id, the swept values, status (no metrics: no point has results).
  std::istringstream results(read_text(dir.file("s/results.csv")));
  std::map<std::string, std::string> status;
  for (std::string line; std::getline(results, line);) {
    status[line.substr(0, line.find(','))] = line.substr(line.rfind(',') + 1);
  }
  CHECK(status[plan.run_id(0)] == "interrupted");
  CHECK(status[plan.run_id(1)] == "failed");
  CHECK(status[plan.run_id(2)] == "missing");
  std::vector<double> failed = csv_column(dir.file("s/table.csv"), "failed");
  std::vector<double> unfinished = csv_column(dir.file("s/table.csv"), "unfinished");
  CHECK(std::accumulate(failed.begin(), failed.end(), 0.0) == 1.0);
  CHECK(std::accumulate(unfinished.begin(), unfinished.end(), 0.0) == 7.0);
}

TEST_CASE("every shipped sweep plans, and every point of every training sweep builds") {
  const std::string configs = std::string(GUIDEDRL_SOURCE_DIR) + "/experiments/configs/sweeps";
  const auto shared = shared_dir();
  if (shared) ::setenv("GUIDEDRL_PAPER_DATA", (*shared + "/data/paper").c_str(), 0);
  for (const auto& entry : std::filesystem::directory_iterator(configs)) {
    // Sweeps over the paper's records need them; the others must build anywhere.
    const bool paper = load_config(entry.path().string()).root.dump().find("GUIDEDRL_PAPER_DATA") !=
                       std::string::npos;
    if (paper && !shared) {
      WARN("skipped " << entry.path().filename() << ": ../shared (paper records) not found");
      continue;
    }
    // The dry run also checks that the simulate sweeps plan (lqr_mismatch_map: 4000 points).
    TempDir dir;
    const CommandResult r = run_guidedrl("sweep " + entry.path().string() + " --out " +
                                         dir.file("sweep") + " --dry-run");
    INFO(entry.path().filename() << ": " << r.err);
    REQUIRE(r.status == 0);
    const Json plan = read_json(dir.file("sweep/sweep.json"));
    if (plan["spec"]["command"] != "run") continue;
    for (const auto& point : std::filesystem::directory_iterator(dir.file("sweep/runs"))) {
      INFO(point.path());
      CHECK_NOTHROW(
          Trainer(load_config(point.path().string() + "/config.json"), dir.file("unused")));
    }
  }
}

TEST_CASE("commands that read no config reject --set instead of ignoring it") {
  TempDir dir;
  for (const std::string& command :
       {"report " + dir.path(), std::string("bench env --seconds 0.01")}) {
    const CommandResult r = run_guidedrl(command + " --set seed=1");
    INFO(command << ": " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find("--set") != std::string::npos);
  }
}

TEST_CASE("bad axes fail before anything is written, naming the point and its values") {
  TempDir dir;
  write_text(dir.file("sweep.json"), tiny_sweep().dump());
  const std::string sweep = "sweep " + dir.file("sweep.json") + " --out " + dir.file("out");
  const auto check_refused = [&](const std::string& args, const std::string& expected) {
    const CommandResult r = run_guidedrl(sweep + " " + args);
    INFO(args << ": " << r.err);
    CHECK(r.status == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir.file("out")));
  };
  check_refused("--sweep prior.alpah=1,2", "sweep point 0 (");
  check_refused("--sweep prior.alpah=1,2", "prior.alpah: unknown key; did you mean");
  check_refused("--sweep prior.alpha=-1",
                "--sweep prior.alpha=-1: prior.alpha = -1: expected a number >= 0");
  check_refused("--sweep prior=1", "overlaps the swept path prior.alpha");
  check_refused("--set 'sweep.zip={\"prior.alpha\": [0.1, 0.2], \"seed\": [5, 6]}'",
                "\"prior.alpha\" is swept twice");
  check_refused("--set 'sweep.report.group_by=[\"prior.alpah\"]'",
                "\"prior.alpah\" is not a swept path");
  check_refused("--partition debug", "--partition: only with --executor slurm");
}

TEST_CASE("a --sweep axis replaces the config's axis on the same path") {
  TempDir dir;
  write_text(dir.file("sweep.json"), tiny_sweep().dump());
  const CommandResult r = run_guidedrl("sweep " + dir.file("sweep.json") + " --out " +
                                       dir.file("out") + " --sweep prior.alpha=0.1 --dry-run");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::vector<double> alphas = csv_column(dir.file("out/index.csv"), "prior.alpha");
  CHECK(alphas == std::vector<double>(4, 0.1));  // 1 alpha x 2 action scales x 2 seeds
}
