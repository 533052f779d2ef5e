// `guidedrl run` end to end on tiny networks and short episodes: the run directory, faults
// (NaN, SIGTERM) and --resume.
#include <catch2/catch.hpp>
#include <filesystem>
#include <sstream>

#include "test_support.h"
#include "tiny_run_config.h"

using namespace guidedrl;
using namespace guidedrl::testing;
using Catch::Matchers::Contains;

namespace {

std::vector<std::string> header_of(const std::string& csv_path, int skip = 0) {
  std::istringstream in(read_text(csv_path));
  std::string line;
  for (int i = 0; i <= skip; ++i) std::getline(in, line);
  std::vector<std::string> columns;
  std::istringstream cells(line);
  std::string cell;
  while (std::getline(cells, cell, ',')) columns.push_back(cell);
  return columns;
}

}  // namespace

TEST_CASE("a run directory holds every file and column, summary.json written last") {
  TempDir dir;
  write_text(dir.file("config.json"), tiny_config(4).dump());
  const CommandResult r =
      run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string run = dir.file("run");
  for (const char* file :
       {"config.json", "progress.csv", "monitor.csv", "log.txt", "summary.json", "policy.ts.pt",
        "checkpoints/best/trainer.json", "checkpoints/last/trainer.json", "eval/test/metrics.json",
        "eval/test/timeseries.csv", "eval/test/timeseries_uncontrolled.csv",
        "eval/test/timeseries_prior.csv", "eval/test/timeseries_lqr.csv"}) {
    CHECK(std::filesystem::exists(run + "/" + file));
  }
  const auto columns = header_of(run + "/progress.csv");
  for (const char* column :
       {"episode", "env_steps", "return", "cost", "train_peak_abs_acceleration",
        "train_rms_abs_acceleration", "peak_displacement", "peak_force",
        "uncontrolled_peak_abs_acceleration", "exceeded_uncontrolled", "critic_loss", "actor_loss",
        "lambda", "entropy_weight", "entropy", "eval_cost", "wall_seconds"}) {
    CHECK(std::find(columns.begin(), columns.end(), column) != columns.end());
  }
  CHECK(line_count(read_text(run + "/progress.csv")) == 5);
  CHECK(header_of(run + "/monitor.csv", 1) == std::vector<std::string>{"r", "l", "t"});
  CHECK(read_text(run + "/monitor.csv").rfind("#{\"t_start\"", 0) == 0);

  const Json summary = read_json(run + "/summary.json");
  CHECK(summary["status"] == "ok");
  CHECK(summary["agent_backend"] == "fused");  // LAC's defaults, under agent.backend "auto"
  CHECK(summary["training"]["episodes"] == 4);
  CHECK(summary["training"]["max_train_peak_abs_acceleration"].get<double>() > 0);
  const Json& test = summary["test"]["test"];
  for (const char* baseline : {"uncontrolled", "prior", "lqr"}) {
    CHECK(test[baseline]["peak_abs_acceleration"].get<double>() > 0);
  }
  CHECK(test["ratio_to_uncontrolled"]["rms_abs_acceleration"].get<double>() ==
        Approx(test["rms_abs_acceleration"].get<double>() /
               test["uncontrolled"]["rms_abs_acceleration"].get<double>()));
  const Json metrics = read_json(run + "/eval/test/metrics.json");
  CHECK(metrics["uncontrolled"]["steps"] == 100);
  const Json resolved = read_json(run + "/config.json");
  CHECK(resolved["guidedrl"]["libraries"]["libtorch"].is_string());
  CHECK(resolved["agent"].contains("gamma"));  // defaults echoed

  // An existing run directory is not overwritten without --resume.
  const CommandResult again =
      run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
  CHECK(again.status == 2);
  CHECK(again.err.find("--resume") != std::string::npos);
}

TEST_CASE("learning_starts below a batch drawn without replacement is rejected before training") {
  TempDir dir;
  Json config = tiny_config(2);
  config["train"]["learning_starts"] = 5;  // agent.batch_size is 16
  write_text(dir.file("config.json"), config.dump());
  const CommandResult r =
      run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("train.learning_starts = 5") && Catch::Contains(">= 15"));
  CHECK_FALSE(std::filesystem::exists(dir.file("run")));
}

TEST_CASE("an injected NaN stops the run as diverged, saying where") {
  TempDir dir;
  Json config = tiny_config(4);
  config["train"]["inject_nan_at_step"] = 180;
  const Json summary = diverged_run_summary(dir, config);
  CHECK(summary["reason"].get<std::string>().find("episode 2") != std::string::npos);
  CHECK(summary["training"]["episodes"] == 1);
}

TEST_CASE(
    "SIGTERM saves and reports interrupted, and --resume ends where an uninterrupted run does") {
  check_interrupted_run_resumes_exactly(tiny_config(kInterruptedRunEpisodes));
}

TEST_CASE("a supervised run resumes to the same safety totals as an uninterrupted one") {
  Json config = tiny_config(kInterruptedRunEpisodes);
  // A low limit, so that the supervisor takes over in every episode.
  config["safety"] = {{"limit", {{"fraction_of_uncontrolled", 0.5}}},
                      {"supervisor", {{"trigger", 0.6}, {"release", 0.4}, {"hold", 5}}}};
  const Json summary = check_interrupted_run_resumes_exactly(config);
  CHECK(summary["safety"]["episodes_with_intervention"] == kInterruptedRunEpisodes);
  CHECK(summary["safety"]["supervised_steps"].get<long>() > 0);
}

TEST_CASE("eval tests against the run's own LQR baseline, at alpha = 1 as the run's test does") {
  TempDir dir;
  Json config = tiny_config(1);
  config["test"]["lqr_baseline"] = {
      {"type", "lqr"},
      {"alpha", 0.3},
      {"assumed_model", {{"mass", 1.2}, {"damping", 0.1}, {"stiffness", 90.0}}}};
  write_text(dir.file("config.json"), config.dump());
  REQUIRE(run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run")).status == 0);
  const CommandResult r = run_guidedrl("eval " + dir.file("run") +
                                       " --record builtin:paper_like_test --out " + dir.file("e"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Json run_lqr = read_json(dir.file("run/eval/test/metrics.json"))["lqr"];
  const Json eval_lqr = read_json(dir.file("e/metrics.json"))["lqr"];
  CHECK(eval_lqr["prior"]["alpha"] == 1.0);
  CHECK(eval_lqr["rms_abs_acceleration"] == run_lqr["rms_abs_acceleration"]);
  CHECK(eval_lqr["peak_force"] == run_lqr["peak_force"]);

  // Errors name the flag that set the value: --record for the record, --set for the rest.
  const auto eval_error = [&](const std::string& flags) {
    const CommandResult bad =
        run_guidedrl("eval " + dir.file("run") + " " + flags + " --out " + dir.file("e2"));
    INFO(bad.err);
    CHECK(bad.status == 2);
    CHECK_FALSE(std::filesystem::exists(dir.file("e2")));
    return bad.err;
  };
  CHECK_THAT(eval_error("--record missing.csv"),
             Contains("--record missing.csv: env.ground_motion.path = \"missing.csv\": file not "
                      "found: missing.csv"));  // relative to the working directory
  CHECK_THAT(eval_error("--record builtin:paper_like_test --set test.lqr_baseline.R=0"),
             Contains("--set test.lqr_baseline.R=0: test.lqr_baseline.R = 0"));
}

TEST_CASE("a bad record, baseline or bound fails before training, named where it was set") {
  TempDir dir;
  const auto error_of = [&](const Json& config) {
    write_text(dir.file("config.json"), config.dump());
    const CommandResult r =
        run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(line_count(r.err) == 1);
    CHECK_FALSE(std::filesystem::exists(dir.file("run")));
    return r.err;
  };
  // Eval and test records are run as copies of the env block, the LQR baseline as a copy of the
  // prior's.
  Json config = tiny_config(1);
  config["test"]["records"][0] = {{"name", "x"}, {"type", "record"}, {"path", "missing.csv"}};
  CHECK_THAT(error_of(config), Contains("test.records.0.path = \"missing.csv\""));
  config = tiny_config(1);
  config["eval"]["records"] = {{{"type", "record"}, {"path", "builtin:paper_like_train"}},
                               {{"type", "record"}, {"path", "builtin:nosuch"}}};
  CHECK_THAT(error_of(config), Contains("eval.records.1.path = \"builtin:nosuch\""));
  config = tiny_config(1);
  config["eval"]["records"] = {
      {{"type", "record"}, {"path", "builtin:paper_like_train"}, {"steps", 20000000}}};
  CHECK_THAT(error_of(config), Contains("eval.records.0.steps = 20000000"));
  // A record's name is a directory under eval/: nothing that leaves it.
  config["eval"]["records"] = {
      {{"name", "../x"}, {"type", "record"}, {"path", "builtin:paper_like_train"}}};
  CHECK_THAT(error_of(config),
             Contains("eval.records.0.name = \"../x\": expected a directory name"));
  config = tiny_config(1);
  config["test"]["lqr_baseline"] = config["prior"];
  config["test"]["lqr_baseline"]["assumed_model"]["mass"] = -1.0;
  CHECK_THAT(error_of(config), Contains("test.lqr_baseline.assumed_model.mass = -1"));
  // Of two crossed bounds, the one that was set is named, not the one left at its default.
  config = tiny_config(1);
  config["agent"]["actor"]["log_std_min"] = 5.0;
  CHECK_THAT(error_of(config), Contains("agent.actor.log_std_min = 5.0: expected a number <"));
  config = tiny_config(1);
  config["agent"]["actor"]["log_std_max"] = -30.0;
  CHECK_THAT(error_of(config), Contains("agent.actor.log_std_max = -30.0: expected a number >"));
}

TEST_CASE("resuming a run whose logs lost rows or are another's is refused, touching nothing") {
  TempDir dir;
  const std::string run = interrupted_tiny_run(dir);
  const Json summary = read_json(run + "/summary.json");
  const std::string progress = read_text(run + "/progress.csv");
  const std::string monitor = read_text(run + "/monitor.csv");
  const auto first_lines = [](const std::string& text, int count) {
    size_t end = 0;
    for (int i = 0; i < count; ++i) end = text.find('\n', end) + 1;
    return text.substr(0, end);
  };
  const auto refusal = [&](const std::string& file, const std::string& text) {
    write_text(run + "/" + file, text);
    const CommandResult r =
        run_guidedrl("run " + dir.file("config.json") + " --out " + run + " --resume");
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(line_count(r.err) == 1);
    // Nothing was rewritten or removed, the other log included.
    CHECK(read_text(run + "/" + file) == text);
    CHECK(read_text(run + "/summary.json") == summary.dump());
    CHECK(read_text(run + "/" + (file == "monitor.csv" ? "progress.csv" : "monitor.csv")) ==
          (file == "monitor.csv" ? progress : monitor));
    return r.err;
  };
  CHECK_THAT(refusal("progress.csv", first_lines(progress, 1)),
             Contains("progress.csv: 0 rows, but the run's last checkpoint is after episode 2"));
  write_text(run + "/progress.csv", progress);
  // monitor.csv: a JSON preamble line, the header, then a row per episode; one row lost.
  CHECK_THAT(refusal("monitor.csv", first_lines(monitor, 3)),
             Contains("monitor.csv: 1 rows, but the run's last checkpoint is after episode 2"));
  CHECK_THAT(refusal("monitor.csv", monitor.substr(monitor.find('\n') + 1)),
             Contains("monitor.csv:2: \"") && Contains("where the header \"r,l,t\" belongs"));
  write_text(run + "/monitor.csv", monitor);
  // With the logs whole, the same --resume goes through.
  CHECK(run_guidedrl("run " + dir.file("config.json") + " --out " + run + " --resume").status == 0);
  CHECK(read_json(run + "/summary.json")["status"] == "ok");
}
