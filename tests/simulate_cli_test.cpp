// Bad input through `guidedrl simulate`: one clear line, exit status 2, no output directory.
#include <catch2/catch.hpp>
#include <filesystem>

#include "test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

Json config(const std::string& record) {
  return {{"env",
           {{"type", "duffing"},
            {"steps", 20},
            {"ground_motion", {{"type", "record"}, {"path", record}, {"interpolation", "hold"}}}}},
          {"prior",
           {{"type", "lqr"},
            {"alpha", 1.0},
            {"assumed_model", {{"mass", 1.6}, {"damping", -0.5}, {"stiffness", 181.0}}},
            {"R", 0.01}}}};
}

const char* kGoodRecord = "time_s,ground_accel_m_s2\n0,0\n0.02,1\n0.04,0.5\n0.06,-1\n";

struct Case {
  std::string name;
  std::string record;                  // CSV content
  std::vector<std::string> overrides;  // --set arguments
  std::string expected;                // substring of the error line
};

// simulate on the good record into DIR/out, with one --set.
CommandResult simulate_good_record(const TempDir& dir, const std::string& assignment) {
  write_text(dir.file("record.csv"), kGoodRecord);
  write_text(dir.file("config.json"), config("record.csv").dump());
  return run_guidedrl("simulate " + dir.file("config.json") + " --out " + dir.file("out") +
                      " --set " + assignment);
}

}  // namespace

TEST_CASE("simulate writes config, timeseries and metrics for a good config") {
  TempDir dir;
  const CommandResult r = simulate_good_record(dir, "env.steps=3");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Json metrics = read_json(dir.file("out/metrics.json"));
  CHECK(metrics["steps"] == 3);
  CHECK(metrics["uncontrolled"]["steps"] == 3);
  const Json resolved = read_json(dir.file("out/config.json"));
  CHECK(resolved["env"]["steps"] == 3);
  CHECK(resolved["env"]["mass"] == 1.0);  // defaults are echoed
  CHECK(line_count(read_text(dir.file("out/timeseries.csv"))) == 4);
}

TEST_CASE("a response that turns NaN is diverged, with NaN peaks rather than the finite ones") {
  TempDir dir;
  // 1e200 m/s^2 overflows the plant's state to NaN within two steps.
  const CommandResult r = simulate_good_record(dir, "env.ground_motion.scale=1e200");
  INFO(r.out << r.err);
  CHECK(r.status == 3);
  const Json metrics = read_json(dir.file("out/metrics.json"));
  CHECK(metrics["status"] == "diverged");
  // NaN is written as null; a peak of 0 would hide the divergence behind a finite number.
  CHECK(metrics["peak_displacement"].is_null());
  CHECK(metrics["uncontrolled"]["peak_abs_acceleration"].is_null());
}

TEST_CASE("bad input gives one line naming what is wrong, exit status 2, and no output") {
  const std::vector<Case> cases = {
      {"missing record", "", {}, "record.csv"},
      {"non-numeric cell", "time_s,ground_accel_m_s2\n0,0\n0.02,abc\n", {}, "record.csv:3"},
      {"non-uniform time", "time_s,ground_accel_m_s2\n0,0\n0.02,1\n0.05,2\n", {}, "non-uniform"},
      {"empty file", "time_s,ground_accel_m_s2\n", {}, "empty"},
      {"mass <= 0", kGoodRecord, {"env.mass=0"}, "env.mass = 0: expected a number > 0"},
      {"dt <= 0", kGoodRecord, {"env.dt=-0.01"}, "env.dt = -0.01: expected a number > 0"},
      {"typo'd key", kGoodRecord, {"env.stifness=100"}, "did you mean \"env.stiffness\""},
      {"R <= 0", kGoodRecord, {"prior.R=0"}, "prior.R"},
      {"unknown prior", kGoodRecord, {"prior.type=lqrr"}, "did you mean \"lqr\""},
      {"a file format on a built-in record",
       kGoodRecord,
       {"env.ground_motion.path=builtin:paper_like_test", "env.ground_motion.format=wav"},
       "env.ground_motion.format = \"wav\": a built-in record has its own format"},
      {"typo in a section simulate does not use",
       kGoodRecord,
       {"train.epsiodes=1"},
       "did you mean \"train.episodes\""},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      TempDir dir;
      if (c.name != "missing record") write_text(dir.file("record.csv"), c.record);
      write_text(dir.file("config.json"), config("record.csv").dump());
      std::string args = "simulate " + dir.file("config.json") + " --out " + dir.file("out");
      for (const auto& o : c.overrides) args += " --set '" + o + "'";
      const CommandResult r = run_guidedrl(args);
      INFO(r.err);
      CHECK(r.status == 2);
      CHECK(line_count(r.err) == 1);
      CHECK(r.err.find(c.expected) != std::string::npos);
      CHECK_FALSE(std::filesystem::exists(dir.file("out")));
      CHECK(std::filesystem::is_empty(dir.path()) == false);
      for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
        CHECK(entry.path().filename().string().find("out") == std::string::npos);
      }
    }
  }
}

TEST_CASE("a record path through an unset variable names the variable to set") {
  TempDir dir;
  write_text(dir.file("config.json"),
             config("${GUIDEDRL_TEST_UNSET_DATA}/ground_accel_test.csv").dump());
  const CommandResult r =
      run_guidedrl("simulate " + dir.file("config.json") + " --out " + dir.file("out"),
                   "env -u GUIDEDRL_TEST_UNSET_DATA");
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("GUIDEDRL_TEST_UNSET_DATA") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.file("out")));
}

TEST_CASE("GUIDEDRL_GEMM picks the product kernel, and a bad value fails before any work") {
  TempDir dir;
  const CommandResult bad = run_guidedrl(
      "simulate " + dir.file("config.json") + " --out " + dir.file("out"), "GUIDEDRL_GEMM=avx9");
  INFO(bad.err);
  CHECK(bad.status == 2);
  CHECK(line_count(bad.err) == 1);
  CHECK(bad.err.find("GUIDEDRL_GEMM=\"avx9\"") != std::string::npos);
  CHECK(bad.err.find("\"blas\"") != std::string::npos);
  // The chosen kernel is what `bench update` reports.
  for (const std::string kernel : {"blas", "avx2"}) {
    if (kernel == "avx2" && !(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))) {
      continue;
    }
    const CommandResult r =
        run_guidedrl("bench update --updates 2 --warmup 0", "GUIDEDRL_GEMM=" + kernel);
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK(nlohmann::json::parse(r.out)["gemm_kernel"] == (kernel == "blas" ? "openblas" : "avx2"));
  }
}
