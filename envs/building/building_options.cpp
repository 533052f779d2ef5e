#include "envs/building/building_options.h"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "core/env.h"
#include "core/row_major.h"

namespace guidedrl {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The limits of the Duffing env's integrator: more substeps resolve nothing a control step acts on.
constexpr long long kMaxSubsteps = 10000;

BoucWen read_bouc_wen(ConfigReader& block) {
  block.string("type", std::nullopt, {"bouc_wen"});
  BoucWen h;
  h.alpha = block.number("alpha", std::nullopt, Range::closed(0.0, 1.0));
  h.A = block.number("A", std::nullopt, Range::positive());
  h.beta = block.number("beta", std::nullopt, Range::non_negative());
  h.gamma = block.number("gamma");
  if (h.beta + h.gamma < 0.0) {
    block.fail("gamma", fmt::format("with beta = {} leaves z unbounded; expected beta + gamma >= 0",
                                    h.beta));
  }
  h.n = block.number("n", std::nullopt, Range::at_least(1.0));
  block.done();
  return h;
}

std::vector<BoucWen> read_hysteresis(ConfigReader& block, const StructureModel& structure) {
  if (!block.has("hysteresis")) {
    block.accept("hysteresis");
    return {};
  }
  if (!structure.shear_chain()) {
    block.fail("hysteresis",
               "applies to the storeys of a shear chain; env.structure is given as "
               "matrices (path), which have no storeys; write it as "
               "{\"storeys\": [...]} or remove the hysteresis block");
  }
  const int n = structure.floors();
  const Json& hysteresis = block.raw("hysteresis");
  const bool list_of_blocks =
      hysteresis.is_array() && std::all_of(hysteresis.begin(), hysteresis.end(),
                                           [](const Json& b) { return b.is_object(); });
  if (!hysteresis.is_object() && !list_of_blocks) {
    block.fail("hysteresis",
               "expected one Bouc-Wen block for every storey, {\"type\": "
               "\"bouc_wen\", ...}, or a list of one block per storey");
  }
  if (hysteresis.is_object()) {
    ConfigReader one = block.child("hysteresis");
    return std::vector<BoucWen>(n, read_bouc_wen(one));
  }
  std::vector<ConfigReader> blocks = block.children("hysteresis", 1);
  if (static_cast<int>(blocks.size()) != n) {
    block.fail("hysteresis", fmt::format("has {} blocks for {} storeys; expected one block for "
                                         "every storey or a list of {}",
                                         blocks.size(), n, n));
  }
  std::vector<BoucWen> out;
  for (ConfigReader& b : blocks) out.push_back(read_bouc_wen(b));
  return out;
}

VectorXd read_influence(ConfigReader& block, const std::string& key, int floors) {
  const std::vector<double> v = block.numbers(key);
  if (static_cast<int>(v.size()) != floors) {
    std::string tendon = "1";
    for (int i = 1; i < floors; ++i) tendon += ", 0";
    block.fail(key, fmt::format("has {} entries; expected an influence vector of length {} (the "
                                "force's share on each floor, bottom first, e.g. [{}])",
                                v.size(), floors, tendon));
  }
  const VectorXd influence = VectorXd::Map(v.data(), floors);
  if (influence.isZero()) block.fail(key, "is all zeros; the actuator would act on no floor");
  return influence;
}

Actuator read_actuator(ConfigReader& list_item, int floors) {
  Actuator a;
  a.influence = read_influence(list_item, "influence", floors);
  if (list_item.has("force_limit")) {
    a.force_limit = list_item.number("force_limit", std::nullopt, Range::positive());
  } else {
    list_item.accept("force_limit");
  }
  a.lag = list_item.number("lag", 0.0, Range::non_negative());
  a.delay_steps = static_cast<int>(list_item.integer("delay_steps", 0, Range::closed(0, 1000)));
  list_item.done();
  return a;
}

std::vector<Actuator> read_actuators(ConfigReader& block, int floors) {
  if (!block.has("actuators")) {
    Json tendon = Json::array();
    for (int i = 0; i < floors; ++i) tendon.push_back(i == 0 ? 1.0 : 0.0);
    block.raw("actuators") = Json::array({tendon});
  }
  Json& list = block.raw("actuators");
  if (!list.is_array() || list.empty()) {
    block.fail("actuators",
               "expected a list of actuators, each an influence vector or "
               "{\"influence\": [...], \"force_limit\"?, \"lag\"?, \"delay_steps\"?}");
  }
  if (std::any_of(list.begin(), list.end(), [](const Json& item) { return item.is_number(); })) {
    block.fail("actuators",
               "is a list of numbers; each actuator is an influence vector or an "
               "object: one tendon at floor 1 of three is [[1, 0, 0]]");
  }
  // A bare influence vector is the object form without its options.
  for (Json& item : list) {
    if (item.is_array()) item = Json{{"influence", item}};
  }
  std::vector<Actuator> out;
  for (ConfigReader& item : block.children("actuators")) out.push_back(read_actuator(item, floors));
  return out;
}

// `env.force_limit`: one limit for every actuator or a list of one per actuator, for actuators
// that give no force_limit of their own.
void read_force_limits(ConfigReader& block, std::vector<Actuator>& actuators) {
  if (!block.has("force_limit")) {
    block.accept("force_limit");
    return;
  }
  const size_t m = actuators.size();
  std::vector<double> limits;
  if (block.raw("force_limit").is_array()) {
    limits = block.numbers("force_limit", std::nullopt, std::nullopt, Range::positive());
    if (limits.size() != m) {
      block.fail("force_limit", fmt::format("has {} limits for {} actuators; expected one number "
                                            "for all or a list of {}",
                                            limits.size(), m, m));
    }
  } else {
    limits.assign(m, block.number("force_limit", std::nullopt, Range::positive()));
  }
  for (size_t j = 0; j < m; ++j) {
    if (actuators[j].force_limit) {
      block.fail("force_limit", fmt::format("env.actuators.{} has its own force_limit; give the "
                                            "limits in one place",
                                            j));
    }
    actuators[j].force_limit = limits[j];
  }
}

std::vector<double> read_storey_heights(ConfigReader& block, int floors) {
  if (block.has("storey_heights") && block.raw("storey_heights").is_array()) {
    return block.numbers("storey_heights", std::nullopt, static_cast<size_t>(floors),
                         Range::positive());
  }
  return std::vector<double>(floors, block.number("storey_heights", 1.0, Range::positive()));
}

BuildingCost read_cost(ConfigReader& block) {
  ConfigReader c = block.child("cost");
  BuildingCost cost;
  cost.displacement = c.number("displacement", cost.displacement, Range::non_negative());
  cost.abs_acc = c.number("abs_acc", cost.abs_acc, Range::non_negative());
  cost.force = c.number("force", cost.force, Range::non_negative());
  cost.of_max = c.string("of", "roof", {"roof", "max"}) == "max";
  c.done();
  return cost;
}

void read_integrator(ConfigReader& block, BuildingEnvOptions& o) {
  ConfigReader integrator = block.child("integrator");
  const std::string type =
      integrator.string("type", o.nonlinear() ? "rk4" : "exact", {"exact", "rk4", "dopri5"});
  if (type == "exact" && o.nonlinear()) {
    integrator.fail("type",
                    "\"exact\" solves linear structures; this one has hysteretic or cubic "
                    "storeys: use \"rk4\" or \"dopri5\"");
  }
  o.integrator = type == "exact" ? BuildingEnvOptions::Integrator::kExact
                 : type == "rk4" ? BuildingEnvOptions::Integrator::kRk4
                                 : BuildingEnvOptions::Integrator::kDormandPrince;
  if (type == "rk4") {
    o.substeps = static_cast<int>(
        integrator.integer("substeps", o.substeps, Range::closed(1, kMaxSubsteps)));
  } else if (type == "dopri5") {
    o.dopri.rtol = integrator.number("rtol", o.dopri.rtol, Range::positive());
    o.dopri.atol = integrator.number("atol", o.dopri.atol, Range::positive());
  }
  integrator.done();
}

}  // namespace

MatrixXd BuildingEnvOptions::influence() const {
  MatrixXd B(floors(), actuator_count());
  for (int j = 0; j < actuator_count(); ++j) B.col(j) = actuators[j].influence;
  return B;
}

PriorContext BuildingEnvOptions::prior_context() const {
  PriorContext context;
  context.state_dim = 2 * floors();
  context.force_dim = actuator_count();
  context.control_period = dt;
  context.force_influence = to_row_major(influence());
  return context;
}

BuildingEnvOptions BuildingEnvOptions::from_config(ConfigReader& block) {
  BuildingEnvOptions o;
  ConfigReader structure = block.child("structure", false);
  o.structure = read_structure(structure);
  const int n = o.floors();
  o.hysteresis = read_hysteresis(block, o.structure);
  o.actuators = read_actuators(block, n);
  read_force_limits(block, o.actuators);
  ConfigReader sensors = block.child("sensors");
  o.sensor_noise = sensors.number("noise", 0.0, Range::non_negative());
  o.sensor_quantization = sensors.number("quantization", 0.0, Range::non_negative());
  sensors.done();
  o.cost = read_cost(block);
  o.storey_heights = read_storey_heights(block, n);
  o.dt = read_control_period(block, o.dt);
  o.steps = static_cast<int>(block.integer("steps", o.steps, Range::closed(1, 1e7)));
  // A drift of a tenth of the building's height has long brought it down.
  const double height = std::accumulate(o.storey_heights.begin(), o.storey_heights.end(), 0.0);
  o.divergence_bound = block.number("divergence_bound", 0.1 * height, Range::positive());
  read_integrator(block, o);
  return o;
}

BuildingObservation BuildingObservation::from_config(ConfigReader& block,
                                                     const BuildingEnvOptions& options, bool guided,
                                                     const std::vector<std::string>& names) {
  ConfigReader o = block.child("observation");
  BuildingObservation out;
  std::vector<std::string> paper = {"abs_acc", "ground_acc"};
  for (int j = 1; j <= options.actuator_count(); ++j) {
    paper.push_back(fmt::format("force_rl.{}", j));
    if (guided) paper.push_back(fmt::format("force_prior.{}", j));
  }
  out.signals = o.strings("signals", paper);
  if (out.signals.empty()) o.fail("signals", "is empty; expected at least one signal name");
  for (const std::string& name : out.signals) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      o.fail("signals", fmt::format("names \"{}\"; {}", name, expected_one_of(name, names)));
    }
  }
  out.history = static_cast<int>(o.integer("history", out.history, Range::closed(1, 1000)));
  o.done();
  return out;
}

}  // namespace guidedrl
