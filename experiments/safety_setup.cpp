#include "experiments/safety_setup.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/row_major.h"
#include "policies/control/lqr_prior.h"

namespace guidedrl {

namespace {

std::unique_ptr<Prior> build_fallback(ConfigReader& supervisor, const Json& run_prior,
                                      const PriorContext& context) {
  const double alpha = supervisor.number("alpha", 1.0, Range::non_negative());
  Json& fallback = supervisor.raw("fallback");
  if (fallback.is_null()) {
    if (run_prior.value("type", "zero") == "zero") {
      supervisor.fail("fallback",
                      "missing; the run has no prior (prior.type = zero), so give the "
                      "supervisor's controller as a prior block, e.g. {\"type\": \"lqr\", ...}");
    }
    fallback = run_prior;
  } else if (!fallback.is_object()) {
    supervisor.fail("fallback", "expected a prior block (a JSON object with a \"type\")");
  } else if (fallback.contains("alpha") && fallback["alpha"] != Json(alpha)) {
    // A resolved config echoes the weight into the block; only a different one is a mistake.
    supervisor.fail("fallback",
                    fmt::format("has its own alpha = {}; the fallback's weight is {} = {}",
                                fallback["alpha"].dump(), supervisor.key_path("alpha"), alpha));
  }
  fallback["alpha"] = alpha;
  ConfigReader block = supervisor.child("fallback", false);
  return make_prior(block, context);
}

// The supervisor's prediction model: `safety.supervisor.model` (an oscillator or a structure, as
// an LQR's assumed_model), by default the fallback prior's assumed model.
StructureModel read_prediction_model(ConfigReader& supervisor, const PriorContext& context) {
  if (!supervisor.has("model")) {
    const Json& fallback = supervisor.raw("fallback");
    if (!fallback.contains("assumed_model")) {
      supervisor.fail("model",
                      "missing, and the fallback prior has no assumed_model to predict with; "
                      "give a model as an LQR's assumed_model or set "
                      "safety.supervisor.predict = false");
    }
    supervisor.raw("model") = fallback["assumed_model"];
  }
  ConfigReader block = supervisor.child("model", false);
  return read_plant_model(block, context);
}

}  // namespace

std::unique_ptr<SafetyShield> build_safety_shield(ConfigDocument& doc, const Env& env) {
  // `"safety": null` (e.g. a sweep variant without it) is the same as no block.
  if (!doc.root.contains("safety") || doc.root["safety"].is_null()) return nullptr;
  ConfigReader safety = doc.reader("safety");
  SafetyOptions options = SafetyOptions::from_config(safety);
  const std::vector<std::string>& names = env.signal_names();
  for (const std::string& name : options.response_signals(names)) {
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    ConfigReader limit = safety.child("limit");
    limit.fail("response", fmt::format("watches the signal \"{}\", which this env does not "
                                       "report (\"drift\" watches a building's storeys)",
                                       name));
  }

  SafetyShield::Plant plant;
  plant.control_period = env.prior_context().control_period;
  plant.signal_names = env.signal_names();
  plant.action_dim = env.action_dim();
  if (env.prior() && !env.prior()->is_zero()) plant.guiding_prior = env.prior();
  if (options.supervisor) {
    const PriorContext context = env.prior_context();
    ConfigReader supervisor = safety.child("supervisor");
    plant.fallback = build_fallback(supervisor, doc.root["prior"], context);
    if (options.supervisor->predict) {
      plant.prediction_model = read_prediction_model(supervisor, context);
      plant.influence =
          from_row_major(context.force_influence, context.state_dim / 2, context.force_dim);
    }
  }
  // A simulate config may have no agent: the RL part is then zero, within any range.
  const Json agent = doc.root.contains("agent") && doc.root["agent"].is_object() ? doc.root["agent"]
                                                                                 : Json::object();
  const bool ramp =
      options.authority && options.authority->kind == SafetyOptions::Authority::Kind::kRamp;
  if (ramp && !agent.contains("action_scale")) {
    ConfigReader authority = safety.child("authority");
    authority.fail("type", "\"ramp\" grows to agent.action_scale, which this agent does not have");
  }
  plant.action_scale = agent.value("action_scale", 1.0);
  return std::make_unique<SafetyShield>(std::move(options), std::move(plant));
}

}  // namespace guidedrl
