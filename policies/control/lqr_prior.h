#pragma once

#include <Eigen/Dense>
#include <optional>

#include "core/prior.h"
#include "core/structure.h"

namespace guidedrl {

// m x'' + c x' + k x = u on the state [x, x'].
struct LinearOscillator {
  double mass = 1.0;
  double damping = 0.0;
  double stiffness = 0.0;

  Eigen::Matrix2d A() const;         // [[0, 1], [-k/m, -c/m]]
  Eigen::Vector2d B() const;         // [0, 1/m]
  StructureModel structure() const;  // the same as a one-floor structure
};

// The `prior` block of type "lqr": fψ(q, q') = -K [q; q'], K (m forces x 2n states) designed by
// LQR on an assumed (deliberately wrong) linear model of the plant, or given explicitly.
struct LqrPriorOptions {
  enum class Design { kContinuous, kDiscrete };

  double alpha = 1.0;  // force = α fψ
  // When set, K is taken as given and the model, Q and R are not used.
  std::optional<Eigen::MatrixXd> gain;
  // {mass, damping, stiffness} for a one-storey plant, or a structure block (core/structure.h).
  StructureModel assumed_model = LinearOscillator{}.structure();
  Eigen::MatrixXd influence = Eigen::MatrixXd::Ones(1, 1);  // from PriorContext, n x m
  // For {mass, damping, stiffness}: the paper's diag(500, 1) and 0.01. For a structure block,
  // the paper's choice in the structure's terms, Q = blockdiag(5 K, M) (on one storey the paper's
  // Q), and R = 100 I / k̄, k̄ the mean of K's diagonal (100 times the paper's R = 1 / k).
  Eigen::MatrixXd Q = Eigen::Vector2d(500.0, 1.0).asDiagonal();
  Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 0.01);
  // Continuous: CARE on (A, B). Discrete: DARE on the ZOH model at the control period. An
  // explicit gain is analysed in the same time domain.
  Design design = Design::kContinuous;
  double control_period = 0.02;  // from PriorContext

  // The assumed model's x' = A x + B u on x = [q; q'].
  Eigen::MatrixXd A() const { return assumed_model.state_matrix(); }
  Eigen::MatrixXd B() const { return assumed_model.force_input(influence); }

  // Reads every key of the block but "type" (defaults echoed, ranges checked).
  static LqrPriorOptions from_config(ConfigReader& block, const PriorContext& context);
};

// A linear model of the plant's degrees of freedom (an LQR's assumed model, the supervisor's
// prediction model): {mass, damping, stiffness} for a one-storey plant, or a structure block
// (core/structure.h) with as many floors as the plant.
StructureModel read_plant_model(ConfigReader& model, const PriorContext& context);

struct LqrDesign {
  Eigen::MatrixXd gain;                                             // K, m x 2n
  std::optional<double> residual;                                   // none for an explicit gain
  std::optional<Eigen::VectorXcd> assumed_closed_loop_eigenvalues;  // under u = -α K x
};

// Solves the Riccati equation of the options (or takes the explicit gain). Throws
// RiccatiInputError (policies/control/riccati.h) when the design problem has no stabilising
// solution.
LqrDesign design_lqr(const LqrPriorOptions& options);

// The same, reporting a failed Riccati precondition at the key of `block` it came from
// (Q, R or assumed_model), with the file and the value.
LqrDesign design_lqr(const LqrPriorOptions& options, const ConfigReader& block);

// Eigenvalues of x' = A x + B u under u = -applied_gain x, in the design's time domain: s-plane
// for a continuous design, z-plane of the ZOH model at `control_period` for a discrete one. A zero
// gain gives the open-loop eigenvalues.
Eigen::VectorXcd closed_loop_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         const Eigen::MatrixXd& applied_gain,
                                         LqrPriorOptions::Design design, double control_period);

// A gain as JSON: a flat list for one force (as a config writes it), else a list of rows.
Json gain_json(const Eigen::MatrixXd& gain);

// Re < 0 for a continuous design, |z| < 1 for a discrete one.
bool is_stable(const Eigen::VectorXcd& eigenvalues, LqrPriorOptions::Design design);

// [[re, im], ...]
Json eigenvalues_json(const Eigen::VectorXcd& eigenvalues);

// gain, residual, design, alpha, assumed_closed_loop_eigenvalues (and the control period of a
// discrete design): what LqrPrior::describe() and `guidedrl lqr` report.
Json describe_lqr_design(const LqrPriorOptions& options, const LqrDesign& design);

}  // namespace guidedrl
