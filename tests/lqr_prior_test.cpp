#include "policies/control/lqr_prior.h"

#include <catch2/catch.hpp>

#include "policies/control/riccati.h"
#include "test_support.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

// The paper's prior: LQR on the wrong model m = 1.6, c = -0.5, k = 181.
Json paper_prior() {
  return {{"type", "lqr"},
          {"alpha", 1.0},
          {"assumed_model", {{"mass", 1.6}, {"damping", -0.5}, {"stiffness", 181.0}}}};
}

struct BuiltPrior {
  ConfigDocument doc;
  std::unique_ptr<Prior> prior;
};

BuiltPrior build(const Json& block, PriorContext context = {}) {
  BuiltPrior built;
  built.doc.root = {{"prior", block}};
  built.doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", "/configs"});
  ConfigReader reader = built.doc.reader("prior");
  built.prior = make_prior(reader, context);
  return built;
}

std::string error_of(const Json& block) {
  return input_error_of([&] { build(block); });
}

Json with(Json block, const std::string& key, const Json& value) {
  block[key] = value;
  return block;
}

double force(const Prior& prior, double x, double v) {
  const double state[2] = {x, v};
  double u = 0.0;
  prior.act(state, &u);
  return u;
}

}  // namespace

TEST_CASE("the paper's LQR prior has K = [106.6, 21.5] and acts as -alpha K [x, v]") {
  const BuiltPrior built = build(paper_prior());
  const Json facts = built.prior->describe();
  CHECK(facts["gain"][0].get<double>() == Approx(106.6).epsilon(1e-3));
  CHECK(facts["gain"][1].get<double>() == Approx(21.5).epsilon(1e-3));
  CHECK(facts["residual"].get<double>() <= 1e-8);
  CHECK(facts["design"] == "continuous");
  CHECK(facts["alpha"] == 1.0);
  const double k1 = facts["gain"][0], k2 = facts["gain"][1];
  CHECK(force(*built.prior, 0.01, -0.2) == Approx(-(k1 * 0.01 - k2 * 0.2)).epsilon(1e-15));
  CHECK(built.prior->alpha() == 1.0);
  CHECK_FALSE(built.prior->is_zero());

  // The assumed closed loop is A - B K: trace -(c + k2) / m, determinant (k + k1) / m.
  const Json eigenvalues = facts["assumed_closed_loop_eigenvalues"];
  REQUIRE(eigenvalues.size() == 2);
  const double re = eigenvalues[0][0], im = eigenvalues[0][1];
  CHECK(eigenvalues[1][1].get<double>() == Approx(-im));
  CHECK(2.0 * re == Approx(-(-0.5 + k2) / 1.6));
  CHECK(re * re + im * im == Approx((181.0 + k1) / 1.6));
}

TEST_CASE("defaults of the LQR prior are echoed into the config") {
  const BuiltPrior built = build(paper_prior());
  const Json& echoed = built.doc.root["prior"];
  CHECK(echoed["Q"] == Json::parse("[[500.0, 0.0], [0.0, 1.0]]"));
  CHECK(echoed["R"] == 0.01);
  CHECK(echoed["design"] == "continuous");
}

TEST_CASE("alpha scales the prior's force, and R may be given as [[r]]") {
  const auto full = build(paper_prior());
  const auto half = build(with(paper_prior(), "alpha", 0.5));
  const auto matrix_r = build(with(paper_prior(), "R", Json::parse("[[0.01]]")));
  CHECK(force(*half.prior, 0.03, 0.4) == Approx(0.5 * force(*full.prior, 0.03, 0.4)));
  CHECK(half.prior->alpha() == 0.5);
  CHECK(force(*matrix_r.prior, 0.03, 0.4) == Approx(force(*full.prior, 0.03, 0.4)));
  // The assumed closed loop is reported under the force actually applied, -α K x.
  CHECK(half.prior->describe()["assumed_closed_loop_eigenvalues"] !=
        full.prior->describe()["assumed_closed_loop_eigenvalues"]);
}

TEST_CASE("an explicit gain is used as given, without a model, Q or R") {
  const auto built = build(Json{{"type", "lqr"}, {"alpha", 0.5}, {"gain", {100.0, 20.0}}});
  CHECK(force(*built.prior, 0.1, 0.2) == Approx(-0.5 * (100.0 * 0.1 + 20.0 * 0.2)));
  const Json facts = built.prior->describe();
  CHECK(facts["gain"] == Json::parse("[100.0, 20.0]"));
  CHECK(facts["residual"].is_null());
  CHECK(facts["assumed_closed_loop_eigenvalues"].is_null());
  CHECK_FALSE(built.doc.root["prior"].contains("assumed_model"));

  CHECK(error_of(with(with(paper_prior(), "gain", {100.0, 20.0}), "Q", {{1, 0}, {0, 1}})) ==
        "test.json: prior.assumed_model = {\"damping\":-0.5,\"mass\":1.6,\"stiffness\":181.0}: "
        "not used when prior.gain is given; remove one of the two");
  CHECK(error_of(Json{{"type", "lqr"}, {"gain", {1.0, 2.0, 3.0}}}) ==
        "test.json: prior.gain = [1.0,2.0,3.0]: expected a list of 2 numbers");
}

TEST_CASE("the discrete design uses the DARE on the ZOH model at the control period") {
  PriorContext context;
  context.control_period = 0.02;
  const auto discrete = build(with(paper_prior(), "design", "discrete"), context);
  const auto continuous = build(paper_prior(), context);
  const Json facts = discrete.prior->describe();
  CHECK(facts["design"] == "discrete");
  CHECK(facts["control_period"] == 0.02);
  CHECK(facts["residual"].get<double>() <= 1e-8);
  // The assumed model as the prior holds it: the oscillator as a one-floor structure, whose A and
  // B are the oscillator's (up to rounding: -k/m is computed as -(1/m) k).
  const LinearOscillator oscillator{1.6, -0.5, 181.0};
  const StructureModel model = oscillator.structure();
  const Eigen::MatrixXd A = model.state_matrix(),
                        B = model.force_input(Eigen::MatrixXd::Ones(1, 1));
  CHECK(A.isApprox(Eigen::MatrixXd(oscillator.A()), 1e-15));
  CHECK(B.isApprox(Eigen::MatrixXd(oscillator.B()), 1e-15));
  const DiscreteTimeModel zoh = ZeroOrderHoldDiscretisation(A, B, 0.02);
  const Eigen::MatrixXd K =
      DiscreteAlgebraicRiccatiEquation(zoh.A, zoh.B, Eigen::Vector2d(500.0, 1.0).asDiagonal(),
                                       Eigen::MatrixXd::Constant(1, 1, 0.01))
          .K;
  CHECK(facts["gain"][0] == K(0, 0));
  CHECK(facts["gain"][1] == K(0, 1));
  // At 50 Hz the digital design asks for clearly less gain than the continuous one.
  CHECK(K(0, 0) == Approx(70.58).epsilon(1e-3));
  CHECK(continuous.prior->describe()["gain"][0].get<double>() > 1.5 * K(0, 0));
  for (const auto& z : facts["assumed_closed_loop_eigenvalues"]) {
    CHECK(std::hypot(z[0].get<double>(), z[1].get<double>()) < 1.0);
  }
}

TEST_CASE("the design can be computed from options without building a prior") {
  LqrPriorOptions options;
  options.assumed_model = LinearOscillator{1.6, -0.5, 181.0}.structure();
  options.Q = Eigen::Vector2d(5e4, 100.0).asDiagonal();
  options.R(0, 0) = 1.0;
  const LqrDesign design = design_lqr(options);
  REQUIRE(design.gain.rows() == 1);
  REQUIRE(design.gain.cols() == 2);
  CHECK(design.gain(0, 0) == Approx(106.6).epsilon(1e-3));
  CHECK(design.gain(0, 1) == Approx(21.5).epsilon(1e-3));

  // The true plant m = 1, c = 0.4, k = 100: open loop -0.2 ± 9.998i, stable under the prior.
  const LinearOscillator plant{1.0, 0.4, 100.0};
  const Eigen::MatrixXd A = plant.A(), B = plant.B();
  const auto open = closed_loop_eigenvalues(A, B, Eigen::MatrixXd::Zero(1, 2),
                                            LqrPriorOptions::Design::kContinuous, 0.02);
  const Json open_pairs = eigenvalues_json(open);
  REQUIRE(open_pairs.size() == 2);
  CHECK(open_pairs[0][0].get<double>() == Approx(-0.2));
  CHECK(open_pairs[0][1].get<double>() == Approx(-std::sqrt(100.0 - 0.04)));
  CHECK(open_pairs[1][1].get<double>() == Approx(std::sqrt(100.0 - 0.04)));
  const auto closed =
      closed_loop_eigenvalues(A, B, design.gain, LqrPriorOptions::Design::kContinuous, 0.02);
  CHECK(is_stable(closed, LqrPriorOptions::Design::kContinuous));
  CHECK(closed.real().sum() == Approx(-(0.4 + design.gain(0, 1))));
  const Eigen::MatrixXd pushing = Eigen::RowVector2d(-150.0, 0.0);
  CHECK_FALSE(
      is_stable(closed_loop_eigenvalues(A, B, pushing, LqrPriorOptions::Design::kContinuous, 0.02),
                LqrPriorOptions::Design::kContinuous));
}

TEST_CASE("bad LQR prior blocks are rejected at their JSON path") {
  const Json paper = paper_prior();
  Json model = paper["assumed_model"];
  model["mass"] = -1;
  CHECK(error_of(with(paper, "assumed_model", model)) ==
        "test.json: prior.assumed_model.mass = -1: expected a number > 0");
  CHECK(error_of(with(paper, "R", 0)) == "test.json: prior.R = 0: expected a number > 0");
  CHECK(error_of(with(paper, "R", Json::parse("[[-1.0]]"))) ==
        "test.json: prior.R = [[-1.0]]: is not positive definite (smallest eigenvalue -1); "
        "expected a symmetric positive definite matrix");
  CHECK(error_of(with(paper, "Q", {{1, 0}, {0, -1}})) ==
        "test.json: prior.Q = [[1,0],[0,-1]]: is not positive semidefinite (smallest eigenvalue "
        "-1); expected a symmetric matrix with eigenvalues >= 0");
  CHECK(error_of(with(paper, "Q", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}})) ==
        "test.json: prior.Q = [[1,0,0],[0,1,0],[0,0,1]]: is 3x3; expected 2x2 (as A)");
  // The assumed model is unstable (c < 0), so Q = 0 leaves nothing to stabilise it for.
  CHECK(error_of(with(paper, "Q", {{0, 0}, {0, 0}}))
            .rfind("test.json: prior.Q = [[0,0],[0,0]]: with the assumed model, (Q^1/2, A) is not "
                   "detectable: the mode of A with eigenvalue 0.15625",
                   0) == 0);
  CHECK(error_of(with(paper, "alpha", -0.5)) ==
        "test.json: prior.alpha = -0.5: expected a number >= 0");
  CHECK(error_of(with(paper, "design", "digital")) ==
        "test.json: prior.design = \"digital\": expected one of continuous, discrete");
  CHECK(error_of(Json{{"type", "lqr"}}) ==
        "test.json: prior.assumed_model: missing; expected a JSON object");
  CHECK(error_of(with(paper, "alpah", 0.5))
            .find("prior.alpah: unknown key; did you mean \"prior.alpha\"?") != std::string::npos);

  // {mass, damping, stiffness} is a one-storey model: a plant of two floors needs a structure.
  PriorContext two_floors;
  two_floors.state_dim = 4;
  two_floors.force_influence = {1.0, 0.0};
  CHECK(input_error_of([&] { build(paper, two_floors); }) ==
        "test.json: prior.assumed_model.mass = 1.6: {mass, damping, stiffness} models one storey; "
        "the plant has 2 floors: give a structure ({\"path\": ...} or {\"storeys\": [...]})");
  // An explicit gain has one row of 2n numbers per force.
  PriorContext two_forces;
  two_forces.force_dim = 2;
  two_forces.force_influence = {1.0, 1.0};
  CHECK(input_error_of([&] {
          build(Json{{"type", "lqr"}, {"gain", {100.0, 20.0}}}, two_forces);
        }) ==
        "test.json: prior.gain = [100.0,20.0]: expected a matrix as a list of rows of numbers, "
        "e.g. [[1, 0], [0, 1]]");
  CHECK(input_error_of([&] {
          build(Json{{"type", "lqr"}, {"gain", {{100.0, 20.0}}}}, two_forces);
        }) ==
        "test.json: prior.gain = [[100.0,20.0]]: is 1x2; expected 2 row(s) (one per actuator) "
        "of 2 numbers (the state [q; q'])");
}

TEST_CASE("guidedrl lqr prints the design and its closed loop on the true plant") {
  TempDir dir;
  const Json config = {
      {"description", "the paper's prior"},
      {"env",
       {{"type", "duffing"},
        {"mass", 1.0},
        {"damping", 0.4},
        {"stiffness", 100.0},
        {"ground_motion", {{"type", "record"}, {"path", "${GUIDEDRL_PAPER_DATA}/test.csv"}}}}},
      {"prior", with(paper_prior(), "alpha", 0.5)}};
  write_text(dir.file("config.json"), config.dump());

  const CommandResult r = run_guidedrl("lqr " + dir.file("config.json"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Json out = Json::parse(r.out);
  CHECK(out["gain"][0].get<double>() == Approx(106.6).epsilon(1e-3));
  CHECK(out["gain"][1].get<double>() == Approx(21.5).epsilon(1e-3));
  CHECK(out["residual"].get<double>() <= 1e-8);
  CHECK(out["design"] == "continuous");
  CHECK(out["alpha"] == 0.5);
  CHECK(out["plant_closed_loop_stable"] == true);
  CHECK(out["open_loop_eigenvalues"][0][0].get<double>() == Approx(-0.2));
  // Under u = -0.5 K x the true plant's poles have the sum -(c + 0.5 k2) / m.
  const Json plant = out["plant_closed_loop_eigenvalues"];
  CHECK(plant[0][0].get<double>() + plant[1][0].get<double>() ==
        Approx(-(0.4 + 0.5 * out["gain"][1].get<double>())));
  CHECK(out["assumed_closed_loop_eigenvalues"].size() == 2);

  // A destabilising explicit gain, through --set.
  const CommandResult pushed =
      run_guidedrl("lqr " + dir.file("config.json") +
                   " --set prior.assumed_model=null --set 'prior.gain=[-300, 0]'");
  INFO(pushed.err);
  REQUIRE(pushed.status == 0);
  CHECK(Json::parse(pushed.out)["plant_closed_loop_stable"] == false);
}

TEST_CASE("guidedrl lqr rejects bad input with one line and exit status 2") {
  TempDir dir;
  // The env's type is required (its plant is linearised for the report); the rest defaults.
  write_text(dir.file("config.json"),
             Json{{"env", {{"type", "duffing"}}}, {"prior", paper_prior()}}.dump());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--set prior.R=0", "prior.R = 0: expected a number > 0"},
      {"--set prior.R=-1", "prior.R = -1: expected a number > 0"},
      {"--set prior.alpah=1", "prior.alpah: unknown key; did you mean \"prior.alpha\"?"},
      {"--set env.stifness=1", "env.stifness: unknown key; did you mean \"env.stiffness\"?"},
      {"--set prior.type=zero", "prior.type = \"zero\": expected one of lqr"}};
  for (const auto& [flags, expected] : cases) {
    const CommandResult r = run_guidedrl("lqr " + dir.file("config.json") + " " + flags);
    CAPTURE(flags, r.err);
    CHECK(r.status == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK(r.out.empty());
  }
  const CommandResult missing = run_guidedrl("lqr " + dir.file("absent.json"));
  CHECK(missing.status == 2);
  CHECK(missing.err ==
        "guidedrl: error: " + dir.file("absent.json") + ": cannot open config file\n");
}
