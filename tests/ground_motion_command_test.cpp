#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "test_support.h"

using namespace guidedrl::testing;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

TEST_CASE("ground-motion writes the realisations and a summary that matches the analytical one") {
  TempDir dir;
  write_text(dir.file("kt.json"),
             R"({"type": "kanai_tajimi", "omega_g": 15.6, "zeta_g": 0.6, "s0": 0.01, "dt": 0.01,
                 "duration": 20, "seed": 3})");
  const std::string out = dir.file("out");
  const CommandResult result =
      run_guidedrl("ground-motion " + dir.file("kt.json") + " --out " + out + " --count 200");
  REQUIRE(result.status == 0);
  CHECK(line_count(result.out) == 1);
  CHECK_THAT(result.out, Contains("200 record(s), dt 0.01 s, 2001 samples; sample variance"));

  const guidedrl::Json summary = read_json(out + "/summary.json");
  const double analytical = kPi * 0.01 * 15.6 * (1 + 4 * 0.36) / (2 * 0.6);
  CHECK(summary["analytical_variance"].get<double>() == Approx(analytical).epsilon(1e-10));
  CHECK(std::abs(summary["sample_variance"].get<double>() / analytical - 1.0) < 0.03);
  CHECK(summary["config"]["per_episode"] == "random");

  const auto& psd = summary["welch_psd"];
  CHECK(psd["segment_samples"] == 256);
  // Within 2..40 rad/s the estimate follows S(omega); over the whole band up to the Nyquist
  // frequency it follows S aliased at dt, as samples of the continuous process must.
  double worst = 0.0, worst_aliased = 0.0;
  for (size_t k = 0; k < psd["omega"].size(); ++k) {
    const double omega = psd["omega"][k], estimate = psd["estimate"][k];
    if (omega < 2.0) continue;
    const double aliased = psd["analytical_aliased"][k];
    worst_aliased = std::max(worst_aliased, std::abs(estimate / aliased - 1.0));
    if (omega <= 40.0)
      worst = std::max(worst, std::abs(estimate / psd["analytical"][k].get<double>() - 1.0));
  }
  CHECK(worst < 0.10);
  CHECK(worst_aliased < 0.10);
  CHECK(psd["analytical_aliased"].back() > 2.0 * psd["analytical"].back().get<double>());

  // Each realisation: its CSV, and the PGA, RMS and seed that regenerate it.
  const auto& realisations = summary["realisations"];
  REQUIRE(realisations.size() == 200);
  CHECK(realisations[0]["seed"] != realisations[1]["seed"]);
  const std::string csv = read_text(out + "/" + realisations[7]["file"].get<std::string>());
  CHECK(csv.rfind("time_s,ground_accel_m_s2\n0,", 0) == 0);
  CHECK(line_count(csv) == 2002);
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  double peak = 0.0, sum_squares = 0.0, last_time = 0.0;
  while (std::getline(lines, line)) {
    const double a = std::stod(line.substr(line.find(',') + 1));
    last_time = std::stod(line.substr(0, line.find(',')));
    peak = std::max(peak, std::abs(a)), sum_squares += a * a;
  }
  CHECK(last_time == 20.0);
  CHECK(realisations[7]["pga"].get<double>() == Approx(peak).epsilon(1e-12));
  CHECK(realisations[7]["rms"].get<double>() == Approx(std::sqrt(sum_squares / 2001)));

  write_text(dir.file("again.json"), R"({"type": "kanai_tajimi", "s0": 0.01, "dt": 0.01,
      "per_episode": "fixed", "seed": )" +
                                         realisations[7]["seed"].dump() + "}");
  REQUIRE(run_guidedrl("ground-motion " + dir.file("again.json") + " --out " + dir.file("again"))
              .status == 0);
  CHECK(read_text(dir.file("again") + "/realisation_000.csv") == csv);
}

TEST_CASE("ground-motion on records: no analytical variance, and --set overrides") {
  TempDir dir;
  write_text(dir.file("list.json"),
             R"({"type": "list", "records": [{"path": "builtin:paper_like_train"},
                                             {"path": "builtin:paper_like_test"}]})");
  const CommandResult result = run_guidedrl("ground-motion " + dir.file("list.json") + " --out " +
                                            dir.file("out") + " --count 3 --set per_episode=fixed");
  REQUIRE(result.status == 0);
  const guidedrl::Json summary = read_json(dir.file("out") + "/summary.json");
  CHECK(summary["analytical_variance"].is_null());
  CHECK(!summary.contains("variance_relative_error"));
  CHECK(summary["welch_psd"]["estimate"].size() == 129);
  CHECK(!summary["welch_psd"].contains("analytical"));
  for (const auto& r : summary["realisations"]) CHECK(r["name"] == "paper_like_train");
  CHECK(summary["realisations"][0]["pga"].get<double>() == Approx(5.7));
}

TEST_CASE("bad ground-motion input exits with status 2, one line, and no output directory") {
  TempDir dir;
  const std::string truncated = dir.file("truncated.AT2"), feet = dir.file("feet.AT2");
  write_text(truncated,
             "PEER\nx\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS= 5, DT= .01 SEC\n 0.1 0.2\n");
  write_text(feet, "PEER\nx\nACCELERATION IN UNITS OF IN/S/S\nNPTS= 2, DT= .01 SEC\n 0.1 0.2\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"path": "truncated.AT2"})", "the header says NPTS = 5, but the file holds 2 values"},
      {R"({"path": "feet.AT2"})", "unknown unit \"IN/S/S\""},
      {R"({"path": "builtin:paper_like_test", "target_pga": -2})",
       "target_pga = -2: expected a number > 0"},
      {R"({"type": "kanai_tajimi", "s0": 0.01, "zeta_g": 0})", "zeta_g = 0: expected a number > 0"},
      {R"({"type": "kanai_tajimi", "s0": 0.01, "dt": -0.01})", "dt = -0.01: expected a number > 0"},
      {R"({"type": "kanai_tajimi", "pga": 1, "dt": 0})", "dt = 0: expected a number > 0"},
  };
  for (const auto& [config, message] : cases) {
    write_text(dir.file("bad.json"), config);
    const CommandResult result =
        run_guidedrl("ground-motion " + dir.file("bad.json") + " --out " + dir.file("out"));
    INFO(config << " -> " << result.err);
    CHECK(result.status == 2);
    CHECK(line_count(result.err) == 1);
    CHECK_THAT(result.err, Contains(message));
    CHECK(!std::filesystem::exists(dir.file("out")));
  }
  CHECK(run_guidedrl("ground-motion " + dir.file("bad.json") + " --out x --count 0").status == 2);
}
