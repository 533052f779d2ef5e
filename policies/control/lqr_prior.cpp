#include "policies/control/lqr_prior.h"

#include <fmt/format.h>

#include "policies/control/riccati.h"

namespace guidedrl {

namespace {

using Design = LqrPriorOptions::Design;

Eigen::MatrixXd to_matrix(const std::vector<std::vector<double>>& rows) {
  Eigen::MatrixXd M(rows.size(), rows.front().size());
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows[i].size(); ++j) M(i, j) = rows[i][j];
  }
  return M;
}

Json to_json(const Eigen::MatrixXd& M) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(row);
  }
  return rows;
}

// ConfigReader::matrix() has no default; writing it in first echoes it like any other default.
Eigen::MatrixXd matrix_or(ConfigReader& block, const std::string& key,
                          const Eigen::MatrixXd& fallback) {
  if (!block.has(key)) block.raw(key) = to_json(fallback);
  return to_matrix(block.matrix(key));
}

const char* design_name(Design design) {
  return design == Design::kContinuous ? "continuous" : "discrete";
}

// The config key a Riccati argument comes from.
std::string config_key(const std::string& argument) {
  if (argument == "Q" || argument == "(Q^1/2, A)") return "Q";
  if (argument == "R") return "R";
  return "assumed_model";
}

class LqrPrior : public Prior {
 public:
  LqrPrior(const LqrPriorOptions& options, const LqrDesign& design)
      : options_(options), design_(design) {}

  void act(const double* state, double* force) const override {
    force[0] = -options_.alpha * (design_.gain(0) * state[0] + design_.gain(1) * state[1]);
  }
  double alpha() const override { return options_.alpha; }
  Json describe() const override { return describe_lqr_design(options_, design_); }
  std::vector<double> linear_gain() const override {
    return {options_.alpha * design_.gain(0), options_.alpha * design_.gain(1)};
  }

 private:
  LqrPriorOptions options_;
  LqrDesign design_;
};

std::unique_ptr<Prior> create(ConfigReader& block, const PriorContext& context) {
  const LqrPriorOptions options = LqrPriorOptions::from_config(block, context);
  return std::make_unique<LqrPrior>(options, design_lqr(options, block));
}

}  // namespace

Eigen::Matrix2d LinearOscillator::A() const {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -stiffness / mass, -damping / mass;
  return A;
}

Eigen::Vector2d LinearOscillator::B() const { return {0.0, 1.0 / mass}; }

LqrPriorOptions LqrPriorOptions::from_config(ConfigReader& block, const PriorContext& context) {
  if (context.state_dim != 2 || context.force_dim != 1) {
    block.fail("type", fmt::format("acts on the state [x, x'] with one force; this plant has {} "
                                   "measured states and {} forces",
                                   context.state_dim, context.force_dim));
  }
  LqrPriorOptions o;
  o.control_period = context.control_period;
  o.alpha = block.number("alpha", o.alpha, Range::non_negative());
  const std::string design = block.string("design", "continuous", {"continuous", "discrete"});
  o.design = design == "continuous" ? Design::kContinuous : Design::kDiscrete;

  if (block.has("gain")) {
    const std::vector<double> k = block.numbers("gain", std::nullopt, 2);
    o.gain = Eigen::RowVector2d(k[0], k[1]);
    for (const char* unused : {"assumed_model", "Q", "R"}) {
      if (block.has(unused)) {
        block.fail(unused,
                   "not used when " + block.key_path("gain") + " is given; remove one of the two");
      }
      block.accept(unused);  // null, e.g. removed by --set prior.Q=null
    }
    return o;
  }
  ConfigReader model = block.child("assumed_model", false);
  o.assumed_model.mass = model.number("mass", std::nullopt, Range::positive());
  o.assumed_model.damping = model.number("damping");
  o.assumed_model.stiffness = model.number("stiffness");
  model.done();
  o.Q = matrix_or(block, "Q", o.Q);
  // R is a number or a 1x1 matrix [[r]].
  if (block.has("R") && block.raw("R").is_array()) {
    o.R = to_matrix(block.matrix("R"));
  } else {
    o.R(0, 0) = block.number("R", o.R(0, 0), Range::positive());
  }
  return o;
}

LqrDesign design_lqr(const LqrPriorOptions& options) {
  LqrDesign design;
  if (options.gain) {
    design.gain = *options.gain;
    return design;
  }
  const LinearOscillator& model = options.assumed_model;
  AlgebraicRiccatiSolution solution;
  if (options.design == Design::kContinuous) {
    solution = ContinuousAlgebraicRiccatiEquation(model.A(), model.B(), options.Q, options.R);
  } else {
    const DiscreteTimeModel zoh =
        ZeroOrderHoldDiscretisation(model.A(), model.B(), options.control_period);
    solution = DiscreteAlgebraicRiccatiEquation(zoh.A, zoh.B, options.Q, options.R);
  }
  design.gain = solution.K;
  design.residual = solution.residual;
  design.assumed_closed_loop_eigenvalues = closed_loop_eigenvalues(
      model, options.alpha * design.gain, options.design, options.control_period);
  return design;
}

LqrDesign design_lqr(const LqrPriorOptions& options, const ConfigReader& block) {
  try {
    return design_lqr(options);
  } catch (const RiccatiInputError& e) {
    const std::string key = config_key(e.argument);
    block.fail(key, e.argument == "(Q^1/2, A)" ? "with the assumed model, (Q^1/2, A) is " + e.reason
                                               : e.reason);
  }
}

Eigen::VectorXcd closed_loop_eigenvalues(const LinearOscillator& model,
                                         const Eigen::RowVector2d& applied_gain, Design design,
                                         double control_period) {
  if (design == Design::kContinuous) {
    return sorted_eigenvalues(model.A() - model.B() * applied_gain);
  }
  const DiscreteTimeModel zoh = ZeroOrderHoldDiscretisation(model.A(), model.B(), control_period);
  return sorted_eigenvalues(zoh.A - zoh.B * applied_gain);
}

bool is_stable(const Eigen::VectorXcd& eigenvalues, Design design) {
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    const bool stable = design == Design::kContinuous ? eigenvalues(i).real() < 0.0
                                                      : std::abs(eigenvalues(i)) < 1.0;
    if (!stable) return false;
  }
  return true;
}

Json eigenvalues_json(const Eigen::VectorXcd& eigenvalues) {
  Json pairs = Json::array();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    pairs.push_back({eigenvalues(i).real(), eigenvalues(i).imag()});
  }
  return pairs;
}

Json describe_lqr_design(const LqrPriorOptions& options, const LqrDesign& design) {
  Json out = {{"gain", {design.gain(0), design.gain(1)}},
              {"residual", design.residual ? Json(*design.residual) : Json()},
              {"design", design_name(options.design)},
              {"alpha", options.alpha},
              {"assumed_closed_loop_eigenvalues",
               design.assumed_closed_loop_eigenvalues
                   ? eigenvalues_json(*design.assumed_closed_loop_eigenvalues)
                   : Json()}};
  if (options.design == Design::kDiscrete) out["control_period"] = options.control_period;
  return out;
}

GUIDEDRL_REGISTER(PriorRegistry, "lqr", create);

}  // namespace guidedrl
