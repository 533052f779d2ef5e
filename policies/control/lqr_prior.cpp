#include "policies/control/lqr_prior.h"

#include <fmt/format.h>

#include <stdexcept>

#include "core/row_major.h"
#include "policies/control/riccati.h"

namespace guidedrl {

namespace {

using Design = LqrPriorOptions::Design;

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
  return from_rows(block.matrix(key));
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
    const Eigen::Index m = design_.gain.rows(), n = design_.gain.cols();
    for (Eigen::Index j = 0; j < m; ++j) {
      double sum = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) sum += design_.gain(j, i) * state[i];
      force[j] = -options_.alpha * sum;
    }
  }
  double alpha() const override { return options_.alpha; }
  Json describe() const override { return describe_lqr_design(options_, design_); }
  std::vector<double> linear_gain() const override {
    std::vector<double> out;
    for (Eigen::Index j = 0; j < design_.gain.rows(); ++j) {
      for (Eigen::Index i = 0; i < design_.gain.cols(); ++i) {
        out.push_back(options_.alpha * design_.gain(j, i));
      }
    }
    return out;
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

StructureModel LinearOscillator::structure() const {
  StructureModel model;
  model.mass = Eigen::MatrixXd::Constant(1, 1, mass);
  model.damping = Eigen::MatrixXd::Constant(1, 1, damping);
  model.stiffness = Eigen::MatrixXd::Constant(1, 1, stiffness);
  model.name = "oscillator";
  return model;
}

namespace {

// R = 100 I / k̄ by default for a structure: the paper's one-storey weight (R = 1 / k) asks a
// continuous design for poles that a 50 Hz control step cannot follow on the stiff upper modes of
// the built-in buildings; a hundred times it keeps them within reach.
constexpr double kBuildingForceWeight = 100.0;

Eigen::MatrixXd read_influence(const PriorContext& context) {
  const int n = context.state_dim / 2, m = context.force_dim;
  if (context.force_influence.size() != static_cast<size_t>(n) * m) {
    throw std::invalid_argument(fmt::format(
        "PriorContext: force_influence holds {} values for {} degrees of freedom x {} forces",
        context.force_influence.size(), n, m));
  }
  return from_row_major(context.force_influence, n, m);
}

// K as m x 2n: a flat list of 2n numbers for one force, or m rows of 2n.
Eigen::MatrixXd read_gain(ConfigReader& block, const PriorContext& context) {
  const int states = context.state_dim, forces = context.force_dim;
  if (forces == 1 && !(block.raw("gain").is_array() && !block.raw("gain").empty() &&
                       block.raw("gain")[0].is_array())) {
    const std::vector<double> k = block.numbers("gain", std::nullopt, states);
    return Eigen::RowVectorXd::Map(k.data(), states);
  }
  const Eigen::MatrixXd K = from_rows(block.matrix("gain"));
  if (K.rows() != forces || K.cols() != states) {
    block.fail("gain", fmt::format("is {}x{}; expected {} row(s) (one per actuator) of {} numbers "
                                   "(the state [q; q'])",
                                   K.rows(), K.cols(), forces, states));
  }
  return K;
}

}  // namespace

StructureModel read_plant_model(ConfigReader& model, const PriorContext& context) {
  const int floors = context.state_dim / 2;
  if (model.has("path") || model.has("storeys")) {
    StructureModel structure = read_structure(model);
    if (structure.floors() != floors) {
      model.fail(model.has("path") ? "path" : "storeys",
                 fmt::format("has {} floors; the plant has {}", structure.floors(), floors));
    }
    return structure;
  }
  if (floors != 1) {
    model.fail("mass", fmt::format("{{mass, damping, stiffness}} models one storey; the plant has "
                                   "{} floors: give a structure ({{\"path\": ...}} or "
                                   "{{\"storeys\": [...]}})",
                                   floors));
  }
  LinearOscillator oscillator;
  oscillator.mass = model.number("mass", std::nullopt, Range::positive());
  oscillator.damping = model.number("damping");
  oscillator.stiffness = model.number("stiffness");
  model.done();
  return oscillator.structure();
}

LqrPriorOptions LqrPriorOptions::from_config(ConfigReader& block, const PriorContext& context) {
  LqrPriorOptions o;
  o.control_period = context.control_period;
  o.influence = read_influence(context);
  o.alpha = block.number("alpha", o.alpha, Range::non_negative());
  const std::string design = block.string("design", "continuous", {"continuous", "discrete"});
  o.design = design == "continuous" ? Design::kContinuous : Design::kDiscrete;

  if (block.has("gain")) {
    o.gain = read_gain(block, context);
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
  const bool oscillator = !model.has("path") && !model.has("storeys");
  o.assumed_model = read_plant_model(model, context);
  if (!oscillator) {
    const Eigen::MatrixXd& K = o.assumed_model.stiffness;
    const int n = o.assumed_model.floors();
    o.Q = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    o.Q.topLeftCorner(n, n) = 5.0 * K;
    o.Q.bottomRightCorner(n, n) = o.assumed_model.mass;
    o.R = Eigen::MatrixXd::Identity(context.force_dim, context.force_dim) *
          (kBuildingForceWeight / (K.trace() / n));
  }
  o.Q = matrix_or(block, "Q", o.Q);
  // R is a number (r I) or a matrix.
  if (block.has("R") && block.raw("R").is_array()) {
    o.R = from_rows(block.matrix("R"));
  } else {
    const double r = block.number("R", o.R(0, 0), Range::positive());
    o.R = r * Eigen::MatrixXd::Identity(context.force_dim, context.force_dim);
  }
  return o;
}

LqrDesign design_lqr(const LqrPriorOptions& options) {
  LqrDesign design;
  if (options.gain) {
    design.gain = *options.gain;
    return design;
  }
  const Eigen::MatrixXd A = options.A(), B = options.B();
  AlgebraicRiccatiSolution solution;
  if (options.design == Design::kContinuous) {
    solution = ContinuousAlgebraicRiccatiEquation(A, B, options.Q, options.R);
  } else {
    const DiscreteTimeModel zoh = ZeroOrderHoldDiscretisation(A, B, options.control_period);
    solution = DiscreteAlgebraicRiccatiEquation(zoh.A, zoh.B, options.Q, options.R);
  }
  design.gain = solution.K;
  design.residual = solution.residual;
  design.assumed_closed_loop_eigenvalues = closed_loop_eigenvalues(
      A, B, options.alpha * design.gain, options.design, options.control_period);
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

Eigen::VectorXcd closed_loop_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         const Eigen::MatrixXd& applied_gain, Design design,
                                         double control_period) {
  if (design == Design::kContinuous) return sorted_eigenvalues(A - B * applied_gain);
  const DiscreteTimeModel zoh = ZeroOrderHoldDiscretisation(A, B, control_period);
  return sorted_eigenvalues(zoh.A - zoh.B * applied_gain);
}

Json gain_json(const Eigen::MatrixXd& gain) {
  if (gain.rows() != 1) return to_json(gain);
  Json flat = Json::array();
  for (Eigen::Index i = 0; i < gain.cols(); ++i) flat.push_back(gain(0, i));
  return flat;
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
  Json out = {{"gain", gain_json(design.gain)},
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
