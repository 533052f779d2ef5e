#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// What a building's response adds: the roof's and the worst floor's or storey's values, and the
// raw values of the structural-control benchmark criteria.
struct BuildingResponse {
  double peak_roof_displacement = 0, rms_roof_displacement = 0;
  double peak_floor_abs_acceleration = 0, rms_roof_abs_acceleration = 0;
  double peak_interstorey_drift = 0;
  double peak_force = 0;  // the largest over actuators
  // Criteria: drift ratios (drift over storey height) and floor accelerations, the peak over
  // storeys or floors of each one's peak or RMS; base shear 1ᵀ M (q'' + 1 a_g); stroke, the drift
  // across each actuator; the peak force over the building's weight (absent without a weight).
  double peak_drift_ratio = 0, rms_drift_ratio = 0;
  double peak_floor_acceleration = 0, rms_floor_acceleration = 0;
  double peak_base_shear = 0, peak_stroke = 0;
  std::optional<double> peak_force_over_weight;
};

// Peak and RMS of the structural response over an episode, taken at the control-step ends
// (structural-control benchmark practice). For a building, peak_displacement is the roof's and
// peak_abs_acceleration the largest over floors, and `building` holds the rest.
struct ResponseMetrics {
  double peak_displacement = 0, rms_displacement = 0;
  double peak_velocity = 0, rms_velocity = 0;
  double peak_abs_acceleration = 0, rms_abs_acceleration = 0;
  double peak_force = 0, rms_force = 0;
  int steps = 0;
  std::optional<BuildingResponse> building;

  // The keys of names() and, for a building, its BuildingResponse keys and a "criteria" object
  // whose entries are {"value": raw, "normalized": null} (see normalize_criteria()).
  Json to_json() const;
  static const std::vector<std::string>& names();  // the keys every env reports, in order
};

// Fills each criterion's "normalized" in `metrics` (a to_json() object) with its value over the
// same criterion of `uncontrolled` (the uncontrolled response on the same record); null where the
// uncontrolled value is zero (the control force) or missing.
void normalize_criteria(Json& metrics, const Json& uncontrolled);

// Accumulates ResponseMetrics from an env's step signals (found by name: x, v, abs_acc, force;
// for a building also x.k, abs_acc.k, drift.k, force.k, stroke.k and base_shear). A building's
// storey heights and weight come from its episode info (Env::episode_info()["structure"]).
class ResponseAccumulator {
 public:
  explicit ResponseAccumulator(const std::vector<std::string>& signal_names,
                               const Json& episode_info = Json::object());
  void add(const std::vector<double>& signals);
  ResponseMetrics finish() const;

 private:
  struct Channel {
    int index;
    double peak = 0, sum_squares = 0;
    void add(double value);
    double rms(int steps) const;
  };
  // The channels of one signal family (x.1, x.2, ...), each divided by its scale.
  struct Family {
    std::vector<Channel> channels;
    std::vector<double> scales;
    void add(const std::vector<double>& signals);
    double peak() const;
    double largest_rms(int steps) const;
  };
  Channel displacement_, velocity_, acceleration_, force_;
  std::optional<Family> floor_acc_, drift_, drift_ratio_, forces_, strokes_;
  std::optional<Channel> base_shear_;
  std::optional<double> weight_;
  int steps_ = 0;
};

}  // namespace guidedrl
