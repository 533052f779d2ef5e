#pragma once

#include <Eigen/Dense>
#include <optional>

#include "core/prior.h"

namespace guidedrl {

// m x'' + c x' + k x = u on the state [x, x'].
struct LinearOscillator {
  double mass = 1.0;
  double damping = 0.0;
  double stiffness = 0.0;

  Eigen::Matrix2d A() const;  // [[0, 1], [-k/m, -c/m]]
  Eigen::Vector2d B() const;  // [0, 1/m]
};

// The `prior` block of type "lqr": fψ(x, x') = -K [x, x'], K designed by LQR on an assumed
// (deliberately wrong) linear model, or given explicitly.
struct LqrPriorOptions {
  enum class Design { kContinuous, kDiscrete };

  double alpha = 1.0;  // force = α fψ
  // When set, K is taken as given and the model, Q and R are not used.
  std::optional<Eigen::RowVector2d> gain;
  LinearOscillator assumed_model;
  Eigen::MatrixXd Q = Eigen::Vector2d(500.0, 1.0).asDiagonal();
  Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 0.01);
  // Continuous: CARE on (A, B). Discrete: DARE on the ZOH model at the control period. An
  // explicit gain is analysed in the same time domain.
  Design design = Design::kContinuous;
  double control_period = 0.02;  // from PriorContext

  // Reads every key of the block but "type" (defaults echoed, ranges checked).
  static LqrPriorOptions from_config(ConfigReader& block, const PriorContext& context);
};

struct LqrDesign {
  Eigen::RowVector2d gain;                                          // K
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

// Eigenvalues of `model` under u = -applied_gain [x, x'], in the design's time domain: s-plane
// for a continuous design, z-plane of the ZOH model at `control_period` for a discrete one. A zero
// gain gives the open-loop eigenvalues.
Eigen::VectorXcd closed_loop_eigenvalues(const LinearOscillator& model,
                                         const Eigen::RowVector2d& applied_gain,
                                         LqrPriorOptions::Design design, double control_period);

// Re < 0 for a continuous design, |z| < 1 for a discrete one.
bool is_stable(const Eigen::VectorXcd& eigenvalues, LqrPriorOptions::Design design);

// [[re, im], ...]
Json eigenvalues_json(const Eigen::VectorXcd& eigenvalues);

// gain, residual, design, alpha, assumed_closed_loop_eigenvalues (and the control period of a
// discrete design): what LqrPrior::describe() and `guidedrl lqr` report.
Json describe_lqr_design(const LqrPriorOptions& options, const LqrDesign& design);

}  // namespace guidedrl
