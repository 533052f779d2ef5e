#pragma once

// Helpers of the building tests: records written as CSV, building env blocks, episodes run to
// their time series, and the reference structures read straight from their JSON files (not
// through read_structure), so that reference solutions share no code with the env.
#include <Eigen/Dense>
#include <cstdio>
#include <string>
#include <vector>

#include "experiments/env_setup.h"
#include "experiments/episode.h"
#include "test_support.h"

namespace guidedrl::testing {

inline std::shared_ptr<const ConfigOrigin> building_origin() {
  return std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", ""});
}

// A one-column CSV record of `samples` at period dt (given in the block, so that no time column
// is rounded), and the ground-motion block that reads it.
inline Json csv_record(const TempDir& dir, const std::string& name,
                       const std::vector<double>& samples, double dt,
                       const std::string& interpolation) {
  std::string csv = "ground_accel_m_s2\n";
  char cell[64];
  for (double a : samples) {
    std::snprintf(cell, sizeof cell, "%.17g\n", a);
    csv += cell;
  }
  const std::string path = dir.file(name + ".csv");
  write_text(path, csv);
  return {{"type", "record"}, {"path", path}, {"dt", dt}, {"interpolation", interpolation}};
}

// An uncontrolled building env block: its default actuator (a tendon at the first floor) stays
// idle under a zero action and the zero prior.
inline Json building_env(const Json& structure, const Json& ground_motion, int steps,
                         double dt = 0.02) {
  return {{"type", "building"},
          {"structure", structure},
          {"ground_motion", ground_motion},
          {"steps", steps},
          {"dt", dt},
          {"divergence_bound", 1e6}};
}

inline const Json& zero_prior() {
  static const Json prior = {{"type", "zero"}};
  return prior;
}

struct Episode {
  Timeseries series;
  EpisodeResult result;

  // One signal over the episode's steps.
  std::vector<double> column(const std::string& name) const {
    const auto it = std::find(series.names.begin(), series.names.end(), name);
    if (it == series.names.end()) throw std::runtime_error("no signal " + name);
    const size_t index = it - series.names.begin();
    std::vector<double> out;
    for (const auto& row : series.rows) out.push_back(row[index]);
    return out;
  }
};

// Runs one episode of the env `env_json` (zero prior) with the given actions (zero by default).
inline Episode run_env(const Json& env_json, const ActionFunction& act = zero_action(),
                       const Json& prior = zero_prior()) {
  ControlledEnv controlled = build_controlled_env(env_json, prior, building_origin());
  Episode episode;
  episode.result = run_episode(*controlled.env, 0, act, &episode.series);
  return episode;
}

// The largest |value| of a series, for tolerances relative to the peak.
inline double peak_of(const std::vector<double>& values) {
  double peak = 0.0;
  for (double v : values) peak = std::max(peak, std::abs(v));
  return peak;
}

inline Eigen::MatrixXd matrix_from_json(const Json& rows) {
  Eigen::MatrixXd M(rows.size(), rows[0].size());
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows[i].size(); ++j) M(i, j) = rows[i][j].get<double>();
  }
  return M;
}

// M, C and K of a built-in structure, from core/structures/NAME.json.
struct Matrices {
  Eigen::MatrixXd M, C, K;
};

inline Matrices builtin_matrices(const std::string& name) {
  const Json file = Json::parse(
      read_text(std::string(GUIDEDRL_SOURCE_DIR) + "/core/structures/" + name + ".json"));
  return {matrix_from_json(file["mass"]), matrix_from_json(file["damping"]),
          matrix_from_json(file["stiffness"])};
}

}  // namespace guidedrl::testing
