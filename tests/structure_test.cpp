// Reading structures: the built-ins, shear chains' matrices and damping, scale, and one
// InputError line naming the file and the JSON path for every bad structure, hysteresis,
// actuator and LQR gain.
#include "core/structure.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "building_test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

StructureModel structure_of(Json block) {
  ConfigReader reader(&block, "env.structure", building_origin());
  return read_structure(reader);
}

// The message of reading a structure block, or "(accepted)".
std::string structure_error(const Json& block) {
  return input_error_of([&] { structure_of(block); });
}

// The message of building the env (and its prior), or "(accepted)".
std::string env_error(const Json& env, const Json& prior = zero_prior()) {
  return input_error_of([&] { build_controlled_env(env, prior, building_origin()); });
}

Json three_storeys() {
  return {{"storeys",
           {{{"mass", 2.0}, {"stiffness", 300.0}, {"damping", 3.0}},
            {{"mass", 1.5}, {"stiffness", 200.0}, {"damping", 2.0}},
            {{"mass", 1.0}, {"stiffness", 100.0}, {"damping", 1.0}}}}};
}

Json building(const Json& structure) {
  return building_env(structure, {{"type", "record"}, {"path", "builtin:paper_like_test"}}, 10);
}

// The undamped modes of (K, M) by this test's own solve: ω ascending and φᵀ M φ = 1.
struct Modes {
  VectorXd omega;
  MatrixXd phi;
};
Modes modes_of(const MatrixXd& K, const MatrixXd& M) {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> solver(K, M);
  return {solver.eigenvalues().cwiseSqrt(), solver.eigenvectors()};
}

// A structure file with the given matrices, as the user would write it.
std::string write_structure(const TempDir& dir, const Json& matrices) {
  const std::string path = dir.file("structure.json");
  write_text(path, matrices.dump());
  return path;
}

void check_one_line(const std::string& message) {
  INFO(message);
  CHECK(message != "(accepted)");
  CHECK(message.find('\n') == std::string::npos);
}

}  // namespace

TEST_CASE("the built-in structures load with their sizes and the matrices of their files") {
  for (const auto& [name, floors] : std::vector<std::pair<std::string, int>>{
           {"three_storey_chung", 3}, {"five_storey_shear", 5}, {"seventy_six_storey", 76}}) {
    INFO(name);
    const StructureModel s = structure_of({{"path", "builtin:" + name}});
    CHECK(s.floors() == floors);
    CHECK(s.name == "builtin:" + name);
    CHECK_FALSE(s.shear_chain());
    const Matrices file = builtin_matrices(name);
    CHECK((s.mass - file.M).cwiseAbs().maxCoeff() <= 1e-12 * file.M.cwiseAbs().maxCoeff());
    CHECK((s.stiffness - file.K).cwiseAbs().maxCoeff() <= 1e-12 * file.K.cwiseAbs().maxCoeff());
    CHECK((s.damping - file.C).cwiseAbs().maxCoeff() <= 1e-12 * file.C.cwiseAbs().maxCoeff());
    // The 76-storey file does not state its mass unit, so no weight is derived from it.
    CHECK(s.mass_in_kg == (name != "seventy_six_storey"));
  }
  const std::vector<std::string> names = builtin_structure_names();
  CHECK(names ==
        std::vector<std::string>{"five_storey_shear", "seventy_six_storey", "three_storey_chung"});
}

TEST_CASE("a shear chain with storey dampers has the tridiagonal K and C of its storeys") {
  const StructureModel s = structure_of(three_storeys());
  REQUIRE(s.floors() == 3);
  CHECK(s.shear_chain());
  MatrixXd M(3, 3), K(3, 3), C(3, 3);
  M << 2, 0, 0, 0, 1.5, 0, 0, 0, 1;
  K << 500, -200, 0, -200, 300, -100, 0, -100, 100;
  C << 5, -2, 0, -2, 3, -1, 0, -1, 1;
  CHECK(s.mass == M);
  CHECK(s.stiffness == K);
  CHECK(s.damping == C);
  CHECK_FALSE(s.has_cubic_storeys());
}

TEST_CASE("Rayleigh damping gives the two target modes their ratios; modal damping every mode") {
  Json chain = three_storeys();
  for (Json& storey : chain["storeys"]) storey.erase("damping");
  MatrixXd M(3, 3), K(3, 3);
  M << 2, 0, 0, 0, 1.5, 0, 0, 0, 1;
  K << 500, -200, 0, -200, 300, -100, 0, -100, 100;
  const Modes modes = modes_of(K, M);

  SECTION("rayleigh") {
    chain["damping"] = {{"rayleigh", {{1, 0.02}, {3, 0.05}}}};
    const StructureModel s = structure_of(chain);
    const MatrixXd modal = modes.phi.transpose() * s.damping * modes.phi;
    // ζ_i = (φ_iᵀ C φ_i) / (2 ω_i); Rayleigh damping is classical (Φᵀ C Φ diagonal).
    CHECK(modal(0, 0) / (2 * modes.omega(0)) == Approx(0.02).epsilon(1e-12));
    CHECK(modal(2, 2) / (2 * modes.omega(2)) == Approx(0.05).epsilon(1e-12));
    // The middle mode's ratio follows from a0 / (2ω) + a1 ω / 2 through the two targets.
    const double w1 = modes.omega(0), w2 = modes.omega(1), w3 = modes.omega(2);
    const double a1 = 2 * (0.05 * w3 - 0.02 * w1) / (w3 * w3 - w1 * w1);
    const double a0 = 2 * 0.02 * w1 - a1 * w1 * w1;
    CHECK(modal(1, 1) / (2 * w2) == Approx(a0 / (2 * w2) + a1 * w2 / 2).epsilon(1e-12));
    CHECK(std::abs(modal(0, 1)) + std::abs(modal(0, 2)) + std::abs(modal(1, 2)) <=
          1e-12 * modal.diagonal().maxCoeff());
  }
  SECTION("modal") {
    chain["damping"] = {{"modal", {0.01, 0.03, 0.07}}};
    const StructureModel s = structure_of(chain);
    const MatrixXd modal = modes.phi.transpose() * s.damping * modes.phi;
    const double ratios[3] = {0.01, 0.03, 0.07};
    for (int i = 0; i < 3; ++i) {
      CHECK(modal(i, i) / (2 * modes.omega(i)) == Approx(ratios[i]).epsilon(1e-12));
    }
    CHECK(std::abs(modal(0, 1)) + std::abs(modal(0, 2)) + std::abs(modal(1, 2)) <=
          1e-12 * modal.diagonal().maxCoeff());
  }
}

TEST_CASE("the five-storey shear chain with modal damping equals builtin:five_storey_shear") {
  const Json chain = {{"storeys",
                       {{{"mass", 25e3}, {"stiffness", 5e6}},
                        {{"mass", 20e3}, {"stiffness", 4e6}},
                        {{"mass", 20e3}, {"stiffness", 4e6}},
                        {{"mass", 18e3}, {"stiffness", 3e6}},
                        {{"mass", 15e3}, {"stiffness", 3e6}}}},
                      {"damping", {{"modal", {0.01, 0.02, 0.03, 0.04, 0.05}}}}};
  const StructureModel s = structure_of(chain);
  const Matrices file = builtin_matrices("five_storey_shear");
  CHECK(s.mass == file.M);
  CHECK(s.stiffness == file.K);
  CHECK((s.damping - file.C).cwiseAbs().maxCoeff() <= 1e-9 * file.C.cwiseAbs().maxCoeff());
}

TEST_CASE("scale multiplies M, K and C, and a shear chain's storeys with them") {
  const StructureModel plain = structure_of({{"path", "builtin:three_storey_chung"}});
  const StructureModel scaled =
      structure_of({{"path", "builtin:three_storey_chung"},
                    {"scale", {{"mass", 2.0}, {"stiffness", 3.0}, {"damping", 0.5}}}});
  CHECK(scaled.mass == 2.0 * plain.mass);
  CHECK(scaled.stiffness == 3.0 * plain.stiffness);
  CHECK(scaled.damping == 0.5 * plain.damping);
  // Natural frequencies scale with sqrt(k / m).
  const VectorXd ratio = scaled.natural_frequencies().cwiseQuotient(plain.natural_frequencies());
  for (int i = 0; i < 3; ++i) CHECK(ratio(i) == Approx(std::sqrt(1.5)).epsilon(1e-12));

  Json chain = three_storeys();
  chain["storeys"][1]["cubic_stiffness"] = 7.0;
  chain["scale"] = {{"mass", 2.0}, {"stiffness", 3.0}, {"damping", 0.5}};
  const StructureModel chain_scaled = structure_of(chain);
  CHECK(chain_scaled.storeys[1].mass == 3.0);
  CHECK(chain_scaled.storeys[1].stiffness == 600.0);
  CHECK(chain_scaled.storeys[1].cubic_stiffness == 21.0);
  CHECK(chain_scaled.storeys[1].damping == 1.0);
  CHECK(chain_scaled.stiffness(1, 1) == 900.0);
  CHECK(chain_scaled.damping(1, 1) == 1.5);
}

TEST_CASE("a bad matrix file is one line naming the file and the matrix") {
  TempDir dir;
  const Json good = {{"mass", {{1.0, 0.0}, {0.0, 1.0}}},
                     {"stiffness", {{2.0, -1.0}, {-1.0, 1.0}}},
                     {"damping", {{0.2, -0.1}, {-0.1, 0.1}}}};
  struct Case {
    std::string name, key;
    Json value;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"non-square",
       "mass",
       {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}},
       "is 2x3; expected a square matrix"},
      {"non-symmetric", "stiffness", {{2.0, -1.0}, {-0.5, 1.0}}, "is not symmetric"},
      {"mass not positive definite", "mass", {{1.0, 2.0}, {2.0, 1.0}}, "is not positive definite"},
      {"a different size",
       "damping",
       {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}},
       "is 3x3 but mass is 2x2; expected matrices of one size"},
      {"a ragged matrix", "stiffness", {{2.0, -1.0}, {-1.0}}, "rows have different lengths"},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      Json matrices = good;
      matrices[c.key] = c.value;
      const std::string file = write_structure(dir, matrices);
      const std::string message = structure_error({{"path", file}});
      check_one_line(message);
      CHECK_THAT(message,
                 Catch::StartsWith(file + ": " + c.key + " = ") && Catch::Contains(c.expected));
    }
  }
  SECTION("the good file reads") {
    CHECK(structure_of({{"path", write_structure(dir, good)}}).floors() == 2);
  }
}

TEST_CASE("bad structure blocks are one line naming the config and the JSON path") {
  SECTION("an unknown built-in suggests the names") {
    const std::string message = structure_error({{"path", "builtin:three_story_chung"}});
    check_one_line(message);
    CHECK_THAT(message,
               Catch::StartsWith("test.json: env.structure.path = \"builtin:three_story_chung\": "
                                 "unknown built-in structure; did you mean "
                                 "\"builtin:three_storey_chung\"?") &&
                   Catch::Contains("builtin:five_storey_shear") &&
                   Catch::Contains("builtin:seventy_six_storey"));
  }
  SECTION("a missing structure file") {
    const std::string message = structure_error({{"path", "/nonexistent/structure.json"}});
    check_one_line(message);
    CHECK_THAT(message, Catch::Contains("/nonexistent/structure.json"));
  }
  SECTION("negative storey parameters") {
    for (const char* key : {"mass", "stiffness", "damping", "cubic_stiffness"}) {
      INFO(key);
      Json chain = three_storeys();
      chain["storeys"][1][key] = -5.0;
      const std::string message = structure_error(chain);
      check_one_line(message);
      CHECK_THAT(message, Catch::StartsWith(std::string("test.json: env.structure.storeys.1.") +
                                            key + " = -5.0: expected a number"));
    }
  }
  SECTION("dampers on some storeys only") {
    Json chain = three_storeys();
    chain["storeys"][2].erase("damping");
    const std::string message = structure_error(chain);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.structure.storeys") &&
                            Catch::Contains("2 of 3 storeys give a damping"));
  }
  SECTION("modal ratios of the wrong count and a Rayleigh mode out of range") {
    Json chain = three_storeys();
    for (Json& storey : chain["storeys"]) storey.erase("damping");
    chain["damping"] = {{"modal", {0.01, 0.02}}};
    std::string message = structure_error(chain);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.structure.damping.modal = [0.01,0.02]"));
    chain["damping"] = {{"rayleigh", {{1, 0.02}, {4, 0.05}}}};
    message = structure_error(chain);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.structure.damping.rayleigh = ") &&
                            Catch::Contains("a mode out of range"));
  }
  SECTION("Rayleigh targets that leave another mode negatively damped") {
    // PRODUCT BUG (fails at 55f1172): read_structure accepts these. With ζ1 = 5 % and ζ2 = 0.1 %,
    // a1 = 2 (ζ2 ω2 - ζ1 ω1) / (ω2² - ω1²) < 0, so ζ3 = a0 / (2 ω3) + a1 ω3 / 2 < 0: a passive
    // building that gains energy. A user who asked for ratios >= 0 should hear so here, not as
    // a divergence of the simulation.
    Json chain = three_storeys();
    for (Json& storey : chain["storeys"]) storey.erase("damping");
    chain["damping"] = {{"rayleigh", {{1, 0.05}, {2, 0.001}}}};
    const std::string message = structure_error(chain);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.structure.damping.rayleigh = "));
  }
  SECTION("both path and storeys") {
    Json chain = three_storeys();
    chain["path"] = "builtin:three_storey_chung";
    const std::string message = structure_error(chain);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.structure.path = "));
  }
}

TEST_CASE("bad building inputs are one line naming the config and the JSON path") {
  SECTION("Bouc-Wen on a matrix structure") {
    Json env = building({{"path", "builtin:three_storey_chung"}});
    env["hysteresis"] = {{"type", "bouc_wen"}, {"alpha", 0.5}, {"A", 1.0},
                         {"beta", 0.5},        {"gamma", 0.5}, {"n", 1.0}};
    const std::string message = env_error(env);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.hysteresis = ") &&
                            Catch::Contains("applies to the storeys of a shear chain"));
  }
  SECTION("a hysteresis list of the wrong length") {
    Json env = building(three_storeys());
    const Json one = {{"type", "bouc_wen"}, {"alpha", 0.5}, {"A", 1.0},
                      {"beta", 0.5},        {"gamma", 0.5}, {"n", 1.0}};
    env["hysteresis"] = {one, one};
    const std::string message = env_error(env);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.hysteresis = ") &&
                            Catch::Contains("has 2 blocks for 3 storeys"));
  }
  SECTION("an influence vector of the wrong length, bare or in an actuator block") {
    Json env = building({{"path", "builtin:three_storey_chung"}});
    env["actuators"] = {{1.0, 0.0}};
    std::string message = env_error(env);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.actuators.0.influence = [1.0,0.0]: "
                                          "has 2 entries; expected an influence vector of "
                                          "length 3"));
    env["actuators"] = {{1.0, 0.0, 0.0}, {{"influence", {0.0, 1.0, 0.0, 0.0}}, {"lag", 0.01}}};
    message = env_error(env);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.actuators.1.influence = ") &&
                            Catch::Contains("has 4 entries"));
  }
  SECTION("an LQR gain whose size does not match the actuators") {
    Json env = building({{"path", "builtin:three_storey_chung"}});
    env["actuators"] = {{1.0, 0.0, 0.0}, {0.0, -1.0, 1.0}};
    // Two actuators on a 3-floor building: K is 2 x 6.
    const Json one_row = {{"type", "lqr"}, {"gain", {{1, 2, 3, 4, 5, 6}}}};
    std::string message = env_error(env, one_row);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: prior.gain = ") &&
                            Catch::Contains("is 1x6; expected 2 row(s)"));
    const Json short_rows = {{"type", "lqr"}, {"gain", {{1, 2, 3, 4}, {5, 6, 7, 8}}}};
    message = env_error(env, short_rows);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: prior.gain = ") && Catch::Contains("is 2x4"));
    // One actuator: a flat list of 6 numbers, not 4.
    env.erase("actuators");
    message = env_error(env, {{"type", "lqr"}, {"gain", {1, 2, 3, 4}}});
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: prior.gain = [1,2,3,4]"));
    // The right sizes are accepted.
    CHECK(env_error(env, {{"type", "lqr"}, {"gain", {1, 2, 3, 4, 5, 6}}}) == "(accepted)");
  }
  SECTION("an assumed model with another number of floors") {
    Json env = building({{"path", "builtin:three_storey_chung"}});
    const Json prior = {{"type", "lqr"},
                        {"assumed_model", {{"path", "builtin:five_storey_shear"}}}};
    const std::string message = env_error(env, prior);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: prior.assumed_model.path = ") &&
                            Catch::Contains("has 5 floors; the plant has 3"));
  }
}

TEST_CASE("simulate with a bad building config exits 2 with one line and leaves no output") {
  TempDir dir;
  Json env = building(three_storeys());
  env["structure"]["storeys"][0]["mass"] = -1.0;
  write_text(dir.file("bad.json"), Json{{"env", env}, {"prior", zero_prior()}}.dump());
  const CommandResult r =
      run_guidedrl("simulate " + dir.file("bad.json") + " --out " + dir.file("out"));
  INFO(r.out << r.err);
  CHECK(r.status == 2);
  CHECK(line_count(r.err) == 1);
  CHECK_THAT(r.err, Catch::Contains("env.structure.storeys.0.mass = -1"));
  CHECK_FALSE(std::filesystem::exists(dir.file("out")));
}
