#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// Storey k of a shear chain: the columns between floor k - 1 (the ground for k = 1) and floor k,
// and floor k's mass. Its force on floor k is -(stiffness d + cubic_stiffness d³ + damping d')
// for the drift d = q_k - q_(k-1); floor k - 1 receives the opposite.
struct Storey {
  double mass = 0.0;
  double stiffness = 0.0;
  double damping = 0.0;  // the storey's own damper; 0 when the chain's damping is modal/Rayleigh
  double cubic_stiffness = 0.0;
};

// M q'' + C q' + K q = B u - M 1 a_g for the floor displacements q relative to the ground,
// bottom floor first (n floors). Shear chains also keep their storeys, for hysteretic and cubic
// storey laws; C then holds all of the damping (storey dampers and modal or Rayleigh damping).
struct StructureModel {
  Eigen::MatrixXd mass, damping, stiffness;  // n x n, symmetric, M > 0
  std::vector<Storey> storeys;               // shear chains only
  bool mass_in_kg = true;  // false when the source does not state the unit: no weight in N
  std::string name;        // "builtin:NAME", the file as given, or "shear chain"

  int floors() const { return static_cast<int>(mass.rows()); }
  bool shear_chain() const { return !storeys.empty(); }
  bool has_cubic_storeys() const;

  // The first-order form x' = A x + B_f u + B_g a_g on x = [q; q'], for the influence matrix
  // (n x m: column j is actuator j's share of its force on each floor).
  Eigen::MatrixXd state_matrix() const;                                 // 2n x 2n
  Eigen::MatrixXd force_input(const Eigen::MatrixXd& influence) const;  // 2n x m
  Eigen::VectorXd ground_input() const;                                 // 2n
  // Undamped natural circular frequencies [rad/s], ascending, and the mass-normalised modes
  // (columns): K φ = ω² M φ, φᵀ M φ = 1.
  Eigen::VectorXd natural_frequencies() const;
  Eigen::MatrixXd modes() const;
};

// Reads a structure block (`env.structure`, an LQR prior's `assumed_model`, the supervisor's
// model), in one of two forms, each with optional "scale": {"mass", "stiffness", "damping"}
// multipliers of M, K and C (and of the storeys' values):
//   {"path": FILE | "builtin:NAME"}: a JSON file with "mass", "stiffness" and "damping" matrices
//     (relative paths against the config's directory; "mass_unit": "unknown" withholds weights);
//   {"storeys": [{"mass", "stiffness", "damping"?, "cubic_stiffness"?}, ...],
//    "damping"?: {"rayleigh": [[mode, ratio], [mode, ratio]]} | {"modal": [ratio per mode]}}:
//     a shear chain, damped by its storeys' dampers (all storeys give one) or by the block.
// Every malformed value is an InputError naming the file and the JSON path.
StructureModel read_structure(ConfigReader& block);

// The n x n matrix of a shear chain's per-storey coefficients c_k (stiffnesses, dampers), storey
// k joining floors k - 1 and k: diagonal c_k + c_(k+1), off-diagonal -c_(k+1).
Eigen::MatrixXd shear_chain_matrix(const std::vector<double>& storey_values);

// The built-in structures' names ("three_storey_chung", ...), for messages and docs.
std::vector<std::string> builtin_structure_names();

}  // namespace guidedrl
