#include "core/structure.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "core/builtin_structures.h"
#include "core/error.h"
#include "core/row_major.h"

namespace guidedrl {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Floors a structure may have: the largest benchmark building has 76, and a step of the exact
// discretisation costs (2n)² operations.
constexpr int kMaxFloors = 500;

// Symmetry up to the rounding of matrices written with 16 significant digits.
constexpr double kSymmetryTolerance = 1e-9;

MatrixXd read_square_symmetric(ConfigReader& file, const std::string& key) {
  const MatrixXd M = from_rows(file.matrix(key));
  if (M.rows() != M.cols()) {
    file.fail(key, fmt::format("is {}x{}; expected a square matrix", M.rows(), M.cols()));
  }
  const double scale = M.cwiseAbs().maxCoeff();
  const double asymmetry = (M - M.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > kSymmetryTolerance * scale) {
    file.fail(key, fmt::format("is not symmetric (largest |M_ij - M_ji| = {:.3g}); expected a "
                               "symmetric matrix",
                               asymmetry));
  }
  return 0.5 * (M + M.transpose());
}

// The JSON of a "path" value: a built-in's text or the file, and the name messages use.
Json load_structure_file(const std::string& path, const ConfigReader& block) {
  if (path.rfind("builtin:", 0) == 0) {
    const auto& files = builtin_structure_files();
    const auto it = files.find(path.substr(8));
    if (it == files.end()) {
      std::vector<std::string> names;
      for (const auto& name : builtin_structure_names()) names.push_back("builtin:" + name);
      block.fail("path", "unknown built-in structure; " + expected_one_of(path, names));
    }
    return Json::parse(it->second);
  }
  return read_json_file(path);
}

StructureModel read_matrix_structure(ConfigReader& block) {
  const std::string path = block.path_value("path");
  Json document = load_structure_file(path, block);
  auto origin = std::make_shared<ConfigOrigin>(
      ConfigOrigin{path, std::filesystem::path(path).parent_path().string()});
  if (!document.is_object()) {
    block.fail("path", "the file is not a JSON object with mass, stiffness and damping matrices");
  }
  ConfigReader file(&document, "", origin);
  StructureModel model;
  model.name = path;
  model.mass = read_square_symmetric(file, "mass");
  model.stiffness = read_square_symmetric(file, "stiffness");
  model.damping = read_square_symmetric(file, "damping");
  for (const char* key : {"stiffness", "damping"}) {
    const MatrixXd& M = std::string(key) == "stiffness" ? model.stiffness : model.damping;
    if (M.rows() != model.mass.rows()) {
      file.fail(key, fmt::format("is {}x{} but mass is {}x{}; expected matrices of one size",
                                 M.rows(), M.cols(), model.mass.rows(), model.mass.cols()));
    }
  }
  if (model.mass.llt().info() != Eigen::Success) {
    file.fail("mass", "is not positive definite; expected a symmetric positive definite matrix");
  }
  // A structure at rest stores energy in every deformation and loses it in every motion.
  if (model.stiffness.llt().info() != Eigen::Success) {
    file.fail("stiffness",
              "is not positive definite; expected a symmetric positive definite matrix");
  }
  const double smallest_damping =
      Eigen::SelfAdjointEigenSolver<MatrixXd>(model.damping, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .minCoeff();
  if (smallest_damping < -kSymmetryTolerance * model.damping.cwiseAbs().maxCoeff()) {
    file.fail("damping", fmt::format("has the eigenvalue {:.3g} < 0; expected a symmetric positive "
                                     "semidefinite matrix",
                                     smallest_damping));
  }
  model.mass_in_kg = file.string("mass_unit", "kg", {"kg", "unknown"}) == "kg";
  return model;
}

// C = M Φ diag(2 ζ ω) Φᵀ M: each mode keeps its own damping ratio.
MatrixXd modal_damping(const StructureModel& model, const VectorXd& ratios) {
  const VectorXd omega = model.natural_frequencies();
  const MatrixXd phi = model.modes();
  const VectorXd diagonal = 2.0 * ratios.cwiseProduct(omega);
  return model.mass * phi * diagonal.asDiagonal() * phi.transpose() * model.mass;
}

// C = a0 M + a1 K with ζ = a0 / (2 ω) + a1 ω / 2 at the two given modes.
MatrixXd rayleigh_damping(const StructureModel& model, ConfigReader& damping) {
  const std::vector<std::vector<double>> pairs = damping.matrix("rayleigh");
  const auto bad = [&](const std::string& why) {
    damping.fail("rayleigh", why +
                                 "; expected [[mode, ratio], [mode, ratio]] with two different "
                                 "modes in 1.." +
                                 std::to_string(model.floors()) + " and ratios >= 0");
  };
  if (pairs.size() != 2 || pairs[0].size() != 2) bad("not two [mode, ratio] pairs");
  const VectorXd omega = model.natural_frequencies();
  Eigen::Matrix2d lhs;
  Eigen::Vector2d rhs;
  for (int i = 0; i < 2; ++i) {
    const double mode = pairs[i][0], ratio = pairs[i][1];
    if (mode != std::floor(mode) || mode < 1 || mode > model.floors()) bad("a mode out of range");
    if (ratio < 0) bad("a negative ratio");
    const double w = omega(static_cast<int>(mode) - 1);
    lhs.row(i) << 1.0 / (2.0 * w), w / 2.0;
    rhs(i) = ratio;
  }
  if (pairs[0][0] == pairs[1][0]) bad("the same mode twice");
  const Eigen::Vector2d a = lhs.partialPivLu().solve(rhs);
  // Outside the two modes the ratio follows a0 / (2 ω) + a1 ω / 2, which is negative for some mode
  // when a0 or a1 is: that building would gain energy on its own.
  for (int i = 0; i < model.floors(); ++i) {
    const double ratio = a(0) / (2.0 * omega(i)) + a(1) * omega(i) / 2.0;
    if (ratio < 0.0) {
      damping.fail("rayleigh", fmt::format("gives mode {} the damping ratio {:.3g} < 0; choose "
                                           "ratios that damp every mode or use modal damping",
                                           i + 1, ratio));
    }
  }
  return a(0) * model.mass + a(1) * model.stiffness;
}

StructureModel read_shear_chain(ConfigReader& block) {
  StructureModel model;
  model.name = "shear chain";
  std::vector<ConfigReader> storeys = block.children("storeys");
  int with_dampers = 0;
  for (ConfigReader& s : storeys) {
    Storey storey;
    storey.mass = s.number("mass", std::nullopt, Range::positive());
    storey.stiffness = s.number("stiffness", std::nullopt, Range::positive());
    storey.cubic_stiffness = s.number("cubic_stiffness", 0.0, Range::non_negative());
    if (s.has("damping")) {
      storey.damping = s.number("damping", std::nullopt, Range::non_negative());
      ++with_dampers;
    }
    s.done();
    model.storeys.push_back(storey);
  }
  std::vector<double> masses, stiffnesses, dampers;
  for (const Storey& s : model.storeys) {
    masses.push_back(s.mass), stiffnesses.push_back(s.stiffness), dampers.push_back(s.damping);
  }
  model.mass = VectorXd::Map(masses.data(), masses.size()).asDiagonal();
  model.stiffness = shear_chain_matrix(stiffnesses);

  const int n = model.floors();
  if (with_dampers != 0 && with_dampers != n) {
    block.fail("storeys", fmt::format("{} of {} storeys give a damping; expected all or none",
                                      with_dampers, n));
  }
  if (with_dampers == n) {
    if (block.has("damping")) {
      block.fail("damping", "the storeys give their own dampers; remove one of the two");
    }
    block.accept("damping");
    model.damping = shear_chain_matrix(dampers);
    return model;
  }
  if (!block.has("damping")) {
    block.fail("damping",
               "missing; give each storey a \"damping\" or the chain's "
               "{\"rayleigh\": [[mode, ratio], [mode, ratio]]} or {\"modal\": [...]}");
  }
  ConfigReader damping = block.child("damping");
  if (damping.has("rayleigh") == damping.has("modal")) {
    damping.fail("rayleigh", "expected exactly one of rayleigh and modal");
  }
  if (damping.has("rayleigh")) {
    model.damping = rayleigh_damping(model, damping);
  } else {
    const std::vector<double> ratios =
        damping.numbers("modal", std::nullopt, static_cast<size_t>(n), Range::non_negative());
    model.damping = modal_damping(model, VectorXd::Map(ratios.data(), n));
  }
  damping.done();
  return model;
}

void apply_scale(ConfigReader& block, StructureModel& model) {
  ConfigReader scale = block.child("scale");
  const double m = scale.number("mass", 1.0, Range::positive());
  const double k = scale.number("stiffness", 1.0, Range::positive());
  const double c = scale.number("damping", 1.0, Range::non_negative());
  scale.done();
  model.mass *= m, model.stiffness *= k, model.damping *= c;
  for (Storey& s : model.storeys) {
    s.mass *= m, s.stiffness *= k, s.cubic_stiffness *= k, s.damping *= c;
  }
}

}  // namespace

MatrixXd shear_chain_matrix(const std::vector<double>& storey) {
  const int n = static_cast<int>(storey.size());
  MatrixXd out = MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    out(k, k) += storey[k];
    if (k > 0) {
      out(k - 1, k - 1) += storey[k];
      out(k, k - 1) -= storey[k];
      out(k - 1, k) -= storey[k];
    }
  }
  return out;
}

bool StructureModel::has_cubic_storeys() const {
  for (const Storey& s : storeys) {
    if (s.cubic_stiffness != 0.0) return true;
  }
  return false;
}

MatrixXd StructureModel::state_matrix() const {
  // Solved rather than multiplied by M⁻¹: one storey then gives -k / m and -c / m exactly.
  const int n = floors();
  const auto lu = mass.partialPivLu();
  MatrixXd A = MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -lu.solve(stiffness);
  A.bottomRightCorner(n, n) = -lu.solve(damping);
  return A;
}

MatrixXd StructureModel::force_input(const MatrixXd& influence) const {
  const int n = floors();
  MatrixXd B = MatrixXd::Zero(2 * n, influence.cols());
  B.bottomRows(n) = mass.partialPivLu().solve(influence);
  return B;
}

VectorXd StructureModel::ground_input() const {
  const int n = floors();
  VectorXd b = VectorXd::Zero(2 * n);
  b.tail(n).setConstant(-1.0);
  return b;
}

VectorXd StructureModel::natural_frequencies() const {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> solver(stiffness, mass);
  return solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

MatrixXd StructureModel::modes() const {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> solver(stiffness, mass);
  return solver.eigenvectors();
}

StructureModel read_structure(ConfigReader& block) {
  if (block.has("path") == block.has("storeys")) {
    block.fail("path",
               "expected exactly one of path (a matrix file or builtin:NAME) and storeys "
               "(a shear chain)");
  }
  StructureModel model = block.has("path") ? read_matrix_structure(block) : read_shear_chain(block);
  if (model.floors() > kMaxFloors) {
    block.fail(block.has("path") ? "path" : "storeys",
               fmt::format("has {} floors; at most {} are accepted (the largest benchmark "
                           "building has 76)",
                           model.floors(), kMaxFloors));
  }
  apply_scale(block, model);
  block.done();
  return model;
}

std::vector<std::string> builtin_structure_names() {
  std::vector<std::string> names;
  for (const auto& entry : builtin_structure_files()) names.push_back(entry.first);
  return names;
}

}  // namespace guidedrl
