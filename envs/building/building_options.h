#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/prior.h"
#include "core/structure.h"
#include "envs/integrators.h"

namespace guidedrl {

// A Bouc-Wen storey: force α k d + (1 - α) k z + k3 d³ with the hysteretic drift z,
// z' = A d' - β |d'| |z|^(n-1) z - γ d' |z|^n.
struct BoucWen {
  double alpha = 1.0, A = 1.0, beta = 0.0, gamma = 0.0, n = 1.0;
};

// One actuator: its force's share on each floor, and how it falls short of the ideal.
struct Actuator {
  Eigen::VectorXd influence;          // n floors
  std::optional<double> force_limit;  // saturation of the commanded force [N]
  double lag = 0.0;                   // first-order time constant [s]; 0: the force follows at once
  int delay_steps = 0;                // control steps between a command and its application
};

struct BuildingCost {
  double displacement = 1.0, abs_acc = 1e-2, force = 1e-3;  // on |x|, |abs acc|, Σ|u_j|
  bool of_max = false;  // the largest |x| and |abs acc| over floors instead of the roof's
};

// The `env` block of type "building" (every key but ground_motion and observation).
struct BuildingEnvOptions {
  StructureModel structure;
  std::vector<BoucWen> hysteresis;  // one per storey; empty for linear storeys
  std::vector<Actuator> actuators;
  double sensor_noise = 0.0;         // standard deviation added to every observed value
  double sensor_quantization = 0.0;  // step observed values are rounded to (0: none)
  BuildingCost cost;
  std::vector<double> storey_heights;  // n, for drift ratios
  double dt = 0.02;
  int steps = 1000;
  double divergence_bound = 0.0;  // |roof displacement| beyond it ends the episode
  // kExact: the matrix-exponential solution (linear structures only).
  enum class Integrator { kExact, kRk4, kDormandPrince } integrator = Integrator::kExact;
  int substeps = 10;  // RK4 steps per control period
  DormandPrinceOptions dopri;

  int floors() const { return structure.floors(); }
  int actuator_count() const { return static_cast<int>(actuators.size()); }
  bool nonlinear() const { return !hysteresis.empty() || structure.has_cubic_storeys(); }
  // n x m: column j is actuator j's influence vector.
  Eigen::MatrixXd influence() const;
  // [q; q'], m forces, the control period and the influence.
  PriorContext prior_context() const;

  static BuildingEnvOptions from_config(ConfigReader& block);
};

// The observation of a building env: `env.observation` {"signals": [...], "history": l}.
struct BuildingObservation {
  std::vector<std::string> signals;
  int history = 4;

  // Defaults to the paper's choice on the roof: abs_acc, ground_acc, then each actuator's
  // force_rl.k and (when guided) force_prior.k.
  static BuildingObservation from_config(ConfigReader& block, const BuildingEnvOptions& options,
                                         bool guided, const std::vector<std::string>& names);
};

}  // namespace guidedrl
