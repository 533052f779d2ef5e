#include "experiments/response_metrics.h"

#include <algorithm>
#include <cmath>

#include "core/env.h"

namespace guidedrl {

namespace {

Json criterion(double value) { return {{"value", value}, {"normalized", nullptr}}; }

}  // namespace

const std::vector<std::string>& ResponseMetrics::names() {
  static const std::vector<std::string> keys = {"peak_displacement",
                                                "rms_displacement",
                                                "peak_velocity",
                                                "rms_velocity",
                                                "peak_abs_acceleration",
                                                "rms_abs_acceleration",
                                                "peak_force",
                                                "rms_force",
                                                "steps"};
  return keys;
}

Json ResponseMetrics::to_json() const {
  Json out = {{"peak_displacement", peak_displacement},
              {"rms_displacement", rms_displacement},
              {"peak_velocity", peak_velocity},
              {"rms_velocity", rms_velocity},
              {"peak_abs_acceleration", peak_abs_acceleration},
              {"rms_abs_acceleration", rms_abs_acceleration},
              {"peak_force", peak_force},
              {"rms_force", rms_force},
              {"steps", steps}};
  if (!building) return out;
  const BuildingResponse& b = *building;
  out["peak_roof_displacement"] = b.peak_roof_displacement;
  out["rms_roof_displacement"] = b.rms_roof_displacement;
  out["peak_floor_abs_acceleration"] = b.peak_floor_abs_acceleration;
  out["rms_roof_abs_acceleration"] = b.rms_roof_abs_acceleration;
  out["peak_interstorey_drift"] = b.peak_interstorey_drift;
  out["criteria"] = {
      {"peak_drift_ratio", criterion(b.peak_drift_ratio)},
      {"rms_drift_ratio", criterion(b.rms_drift_ratio)},
      {"peak_floor_abs_acceleration", criterion(b.peak_floor_acceleration)},
      {"rms_floor_abs_acceleration", criterion(b.rms_floor_acceleration)},
      {"peak_base_shear", criterion(b.peak_base_shear)},
      {"peak_stroke", criterion(b.peak_stroke)},
      {"peak_force_over_weight",
       {{"value", b.peak_force_over_weight ? Json(*b.peak_force_over_weight) : Json()},
        {"normalized", nullptr}}}};
  return out;
}

void normalize_criteria(Json& metrics, const Json& uncontrolled) {
  if (!metrics.contains("criteria")) return;
  for (auto& [name, entry] : metrics["criteria"].items()) {
    const Json* base = nullptr;
    if (uncontrolled.contains("criteria") && uncontrolled["criteria"].contains(name)) {
      base = &uncontrolled["criteria"][name]["value"];
    }
    const bool defined =
        base && base->is_number() && base->get<double>() != 0.0 && entry["value"].is_number();
    entry["normalized"] =
        defined ? Json(entry["value"].get<double>() / base->get<double>()) : Json();
  }
}

void ResponseAccumulator::Channel::add(double value) {
  // A NaN sample makes the peak NaN (std::max would skip it and hide the divergence).
  if (!(std::abs(value) <= peak)) peak = std::isnan(peak) ? peak : std::abs(value);
  sum_squares += value * value;
}

double ResponseAccumulator::Channel::rms(int steps) const {
  return steps == 0 ? 0.0 : std::sqrt(sum_squares / steps);
}

void ResponseAccumulator::Family::add(const std::vector<double>& signals) {
  for (size_t i = 0; i < channels.size(); ++i) {
    channels[i].add(signals[channels[i].index] / scales[i]);
  }
}

double ResponseAccumulator::Family::peak() const {
  double out = 0.0;
  for (const Channel& c : channels) out = std::isnan(c.peak) ? c.peak : std::max(out, c.peak);
  return out;
}

double ResponseAccumulator::Family::largest_rms(int steps) const {
  double out = 0.0;
  for (const Channel& c : channels) out = std::max(out, c.rms(steps));
  return out;
}

ResponseAccumulator::ResponseAccumulator(const std::vector<std::string>& signal_names,
                                         const Json& episode_info)
    : displacement_{signal_index(signal_names, "x", "response metrics")},
      velocity_{signal_index(signal_names, "v", "response metrics")},
      acceleration_{signal_index(signal_names, "abs_acc", "response metrics")},
      force_{signal_index(signal_names, "force", "response metrics")} {
  const std::vector<int> floors = numbered_signals(signal_names, "abs_acc");
  if (floors.empty()) return;
  const auto family = [&](const std::string& name, const std::vector<double>& scales) {
    Family f;
    const std::vector<int> indices = numbered_signals(signal_names, name);
    for (const int index : indices) f.channels.push_back(Channel{index});
    f.scales = scales.empty() ? std::vector<double>(indices.size(), 1.0) : scales;
    return f;
  };
  const Json structure = episode_info.value("structure", Json::object());
  std::vector<double> heights = structure.value("storey_heights", std::vector<double>());
  if (heights.size() != floors.size()) heights.assign(floors.size(), 1.0);
  floor_acc_ = family("abs_acc", {});
  drift_ = family("drift", {});
  drift_ratio_ = family("drift", heights);
  forces_ = family("force", {});
  strokes_ = family("stroke", {});
  base_shear_ = Channel{signal_index(signal_names, "base_shear", "response metrics")};
  if (structure.contains("weight") && structure["weight"].is_number()) {
    weight_ = structure["weight"].get<double>();
  }
}

void ResponseAccumulator::add(const std::vector<double>& signals) {
  for (Channel* c : {&displacement_, &velocity_, &acceleration_, &force_}) {
    c->add(signals[c->index]);
  }
  if (floor_acc_) {
    for (Family* f : {&*floor_acc_, &*drift_, &*drift_ratio_, &*forces_, &*strokes_}) {
      f->add(signals);
    }
    base_shear_->add(signals[base_shear_->index]);
  }
  ++steps_;
}

ResponseMetrics ResponseAccumulator::finish() const {
  ResponseMetrics m;
  m.peak_displacement = displacement_.peak, m.rms_displacement = displacement_.rms(steps_);
  m.peak_velocity = velocity_.peak, m.rms_velocity = velocity_.rms(steps_);
  m.peak_abs_acceleration = acceleration_.peak;
  m.rms_abs_acceleration = acceleration_.rms(steps_);
  m.peak_force = force_.peak, m.rms_force = force_.rms(steps_);
  m.steps = steps_;
  if (!floor_acc_) return m;
  BuildingResponse b;
  b.peak_roof_displacement = displacement_.peak;
  b.rms_roof_displacement = displacement_.rms(steps_);
  b.peak_floor_abs_acceleration = b.peak_floor_acceleration = floor_acc_->peak();
  b.rms_floor_acceleration = floor_acc_->largest_rms(steps_);
  b.rms_roof_abs_acceleration = acceleration_.rms(steps_);
  b.peak_interstorey_drift = drift_->peak();
  b.peak_drift_ratio = drift_ratio_->peak();
  b.rms_drift_ratio = drift_ratio_->largest_rms(steps_);
  b.peak_force = forces_->peak();
  b.peak_base_shear = base_shear_->peak;
  b.peak_stroke = strokes_->peak();
  if (weight_) b.peak_force_over_weight = b.peak_force / *weight_;
  // The worst floor and the largest actuator stand for the building in the common keys.
  m.peak_abs_acceleration = b.peak_floor_abs_acceleration;
  m.rms_abs_acceleration = b.rms_floor_acceleration;
  m.peak_force = b.peak_force;
  m.rms_force = forces_->largest_rms(steps_);
  m.building = b;
  return m;
}

}  // namespace guidedrl
