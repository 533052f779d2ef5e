// The paper's uncontrolled, LQR and half-strength prior responses on its test record, through the
// shipped configs and the command line, against the figures and released series (paper-method §7).
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

struct Simulation {
  Json metrics;
  std::vector<std::vector<double>> series;  // time, x, v, abs_acc, ground_acc, force
};

Simulation simulate(const std::string& shared, const std::string& config, const TempDir& dir) {
  const std::string out = dir.file(config);
  const CommandResult r =
      run_guidedrl(std::string("simulate ") + GUIDEDRL_SOURCE_DIR + "/experiments/configs/paper/" +
                       config + ".json --out " + out,
                   "GUIDEDRL_PAPER_DATA=" + shared + "/data/paper");
  INFO(r.err);
  REQUIRE(r.status == 0);
  Simulation s;
  s.metrics = read_json(out + "/metrics.json");
  std::istringstream csv(read_text(out + "/timeseries.csv"));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    s.series.push_back(row);
  }
  return s;
}

// Reference columns of test_responses.csv by name.
std::vector<double> reference_column(const std::string& shared, const std::string& name) {
  return csv_column(shared + "/data/paper/reference/test_responses.csv", name);
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / a.size(), mb += b[i] / b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::vector<double> column(const Simulation& s, int c) {
  std::vector<double> out;
  for (const auto& row : s.series) out.push_back(row[c]);
  return out;
}

}  // namespace

TEST_CASE("uncontrolled response matches the paper's figures and released series") {
  GUIDEDRL_REQUIRE_SHARED(shared);
  TempDir dir;
  const Simulation s = simulate(*shared, "simulate_uncontrolled", dir);
  CHECK(s.metrics["peak_displacement"].get<double>() == Approx(0.03439).epsilon(0.003));
  CHECK(s.metrics["rms_displacement"].get<double>() == Approx(0.01209).epsilon(0.003));
  CHECK(s.metrics["peak_abs_acceleration"].get<double>() == Approx(3.452).epsilon(0.005));
  CHECK(s.metrics["steps"] == 1000);

  const std::vector<double> reference = reference_column(*shared, "uncontrolled_disp");
  const std::vector<double> x = column(s, 1);
  REQUIRE(x.size() == reference.size());
  double max_error = 0;
  for (size_t i = 0; i < x.size(); ++i)
    max_error = std::max(max_error, std::abs(x[i] - reference[i]));
  CHECK(max_error <= 1e-6);
}

TEST_CASE("LQR from the wrong model (alpha = 1) matches the paper's gain and response") {
  GUIDEDRL_REQUIRE_SHARED(shared);
  TempDir dir;
  const Simulation s = simulate(*shared, "simulate_lqr", dir);
  const Json& gain = s.metrics["prior"]["gain"];
  CHECK(gain[0].get<double>() == Approx(106.6).epsilon(0.001));
  CHECK(gain[1].get<double>() == Approx(21.5).epsilon(0.001));
  CHECK(s.metrics["peak_displacement"].get<double>() == Approx(0.005125).epsilon(0.005));
  CHECK(s.metrics["peak_force"].get<double>() == Approx(2.341).epsilon(0.005));
  CHECK(s.metrics["rms_force"].get<double>() == Approx(0.340).epsilon(0.01));
  CHECK(s.metrics["peak_abs_acceleration"].get<double>() == Approx(2.867).epsilon(0.01));
  // The uncontrolled baseline comes along in the same metrics file.
  CHECK(s.metrics["uncontrolled"]["peak_displacement"].get<double>() ==
        Approx(0.03439).epsilon(0.003));
  CHECK(correlation(column(s, 1), reference_column(*shared, "lqr_disp")) >= 0.995);
}

TEST_CASE("the prior at half strength alone: the baseline the RL part must beat") {
  GUIDEDRL_REQUIRE_SHARED(shared);
  TempDir dir;
  const Simulation s = simulate(*shared, "simulate_prior_half", dir);
  CHECK(s.metrics["peak_abs_acceleration"].get<double>() == Approx(2.187).epsilon(0.01));
  CHECK(s.metrics["rms_abs_acceleration"].get<double>() == Approx(0.301).epsilon(0.01));
}
