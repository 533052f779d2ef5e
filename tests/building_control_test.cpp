// Control of a building: the LQR prior's design against this file's own CARE solution, the
// explicit gain, the safety shield's one-step prediction against this file's own zero-order hold
// of the prediction model, the shield's limit tracking over floors, and `guidedrl run` and
// `guidedrl bench env` on a building end to end.
#include <catch2/catch.hpp>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "building_test_support.h"
#include "experiments/safety_setup.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

const Json kPaperLikeTest = {
    {"type", "record"}, {"path", "builtin:paper_like_test"}, {"interpolation", "hold"}};

// The paper's wrong model of the Chung building: stiffness +30 %, damping halved.
const Json kWrongChung = {{"path", "builtin:three_storey_chung"},
                          {"scale", {{"stiffness", 1.3}, {"damping", 0.5}}}};

// The Chung building with two tendons: between the ground and floor 1, and across storey 3.
Json two_tendon_env(int steps = 10) {
  Json env = building_env({{"path", "builtin:three_storey_chung"}}, kPaperLikeTest, steps);
  env["actuators"] = {{1.0, 0.0, 0.0}, {0.0, -1.0, 1.0}};
  return env;
}

MatrixXd two_tendon_influence() {
  MatrixXd B(3, 2);
  B << 1, 0, 0, -1, 0, 1;
  return B;
}

// The wrong model's matrices, scaled here from the file's.
Matrices wrong_chung() {
  Matrices m = builtin_matrices("three_storey_chung");
  m.K *= 1.3;
  m.C *= 0.5;
  return m;
}

// x' = A x + B u on x = [q; q'], assembled here.
MatrixXd state_matrix(const Matrices& m) {
  const int n = static_cast<int>(m.M.rows());
  MatrixXd A = MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -m.M.ldlt().solve(m.K);
  A.bottomRightCorner(n, n) = -m.M.ldlt().solve(m.C);
  return A;
}

MatrixXd force_input(const Matrices& m, const MatrixXd& influence) {
  const int n = static_cast<int>(m.M.rows());
  MatrixXd B = MatrixXd::Zero(2 * n, influence.cols());
  B.bottomRows(n) = m.M.ldlt().solve(influence);
  return B;
}

// The P of Fᵀ P + P F + W = 0, by the Kronecker form (small systems only).
MatrixXd lyapunov(const MatrixXd& F, const MatrixXd& W) {
  const int s = static_cast<int>(F.rows());
  const MatrixXd I = MatrixXd::Identity(s, s);
  MatrixXd L = MatrixXd::Zero(s * s, s * s);
  // vec(Fᵀ P) = (I ⊗ Fᵀ) vec P, vec(P F) = (Fᵀ ⊗ I) vec P, column-major vec.
  for (int i = 0; i < s; ++i) {
    for (int j = 0; j < s; ++j) {
      L.block(i * s, j * s, s, s) += I(i, j) * F.transpose();
      L.block(i * s, j * s, s, s) += F(j, i) * I;
    }
  }
  const VectorXd w = Eigen::Map<const VectorXd>(W.data(), s * s);
  const VectorXd p = L.fullPivLu().solve(-w);
  const MatrixXd P = Eigen::Map<const MatrixXd>(p.data(), s, s);
  return 0.5 * (P + P.transpose());
}

// The stabilising CARE solution: the stable invariant subspace of the Hamiltonian
// [[A, -B R⁻¹ Bᵀ], [-Q, -Aᵀ]] (eigenvectors), refined by Newton-Kleinman steps.
MatrixXd care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const int s = static_cast<int>(A.rows());
  const MatrixXd Rinv = R.inverse();
  MatrixXd H(2 * s, 2 * s);
  H << A, -B * Rinv * B.transpose(), -Q, -A.transpose();
  Eigen::EigenSolver<MatrixXd> solver(H);
  Eigen::MatrixXcd U(2 * s, s);
  int stable = 0;
  for (int i = 0; i < 2 * s; ++i) {
    if (solver.eigenvalues()(i).real() < 0) U.col(stable++) = solver.eigenvectors().col(i);
  }
  REQUIRE(stable == s);
  const Eigen::MatrixXcd Pc = U.bottomRows(s) * U.topRows(s).inverse();
  MatrixXd P = Pc.real();
  P = 0.5 * (P + P.transpose());
  for (int iteration = 0; iteration < 4; ++iteration) {
    const MatrixXd K = Rinv * B.transpose() * P;
    P = lyapunov(A - B * K, Q + K.transpose() * R * K);
  }
  return P;
}

double relative(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

MatrixXd gain_of(const Json& gain) {
  MatrixXd K(gain.size(), gain[0].size());
  for (size_t j = 0; j < gain.size(); ++j) {
    for (size_t i = 0; i < gain[j].size(); ++i) K(j, i) = gain[j][i].get<double>();
  }
  return K;
}

// What the shield's prediction must be: this file's own exact step of the prediction model
// (exp of [[A, B, b_g], [0, 0, 0]] dt, forces and ground acceleration held), and the watched
// response at x+.
struct OneStep {
  Matrices m;
  MatrixXd influence, Ad, Bu;
  VectorXd Bg;

  OneStep(Matrices model, MatrixXd forces, double dt)
      : m(std::move(model)), influence(std::move(forces)) {
    const int n = static_cast<int>(m.M.rows()), a = static_cast<int>(influence.cols());
    MatrixXd augmented = MatrixXd::Zero(2 * n + a + 1, 2 * n + a + 1);
    augmented.topLeftCorner(2 * n, 2 * n) = state_matrix(m);
    augmented.block(0, 2 * n, 2 * n, a) = force_input(m, influence);
    augmented.block(n, 2 * n + a, n, 1).setConstant(-1.0);
    const MatrixXd e = (augmented * dt).exp();
    Ad = e.topLeftCorner(2 * n, 2 * n);
    Bu = e.block(0, 2 * n, 2 * n, a);
    Bg = e.block(0, 2 * n + a, 2 * n, 1);
  }
  // The largest |response| over the floors (or the roof's displacement) after one step.
  double peak(const std::string& response, const VectorXd& x, const VectorXd& u,
              double ground) const {
    const int n = static_cast<int>(m.M.rows());
    const VectorXd next = Ad * x + Bu * u + Bg * ground;
    const VectorXd q = next.head(n), v = next.tail(n);
    if (response == "abs_acc") {
      return m.M.ldlt().solve(influence * u - m.C * v - m.K * q).cwiseAbs().maxCoeff();
    }
    if (response == "drift") {
      double out = 0;
      for (int k = 0; k < n; ++k) out = std::max(out, std::abs(q(k) - (k > 0 ? q(k - 1) : 0.0)));
      return out;
    }
    return std::abs(q(n - 1));
  }
};

// A run config's env, prior, agent and safety block, with the shield built as a run builds it.
struct ShieldSetup {
  ConfigDocument doc;
  ControlledEnv controlled;
  std::unique_ptr<SafetyShield> shield;
};

std::unique_ptr<ShieldSetup> shield_setup(const Json& env, const Json& prior, const Json& safety) {
  auto setup = std::make_unique<ShieldSetup>();
  setup->doc.root = {{"env", env},
                     {"prior", prior},
                     {"agent", {{"type", "lac"}, {"action_scale", 2000.0}}},
                     {"safety", safety}};
  setup->doc.origin = building_origin();
  setup->controlled = build_controlled_env(env, prior, building_origin());
  setup->shield = build_safety_shield(setup->doc, *setup->controlled.env);
  REQUIRE(setup->shield);
  return setup;
}

std::vector<double> signals_with(const std::vector<std::string>& names,
                                 const std::vector<std::pair<std::string, double>>& values) {
  std::vector<double> s(names.size(), 0.0);
  for (const auto& [name, value] : values) {
    const auto it = std::find(names.begin(), names.end(), name);
    REQUIRE(it != names.end());
    s[it - names.begin()] = value;
  }
  return s;
}

std::vector<double> to_vector(const VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

TEST_CASE("the building LQR prior is the CARE solution for two actuators, with Q and R defaults") {
  Json env = two_tendon_env();
  Json prior = {{"type", "lqr"}, {"assumed_model", kWrongChung}};
  ControlledEnv built = build_controlled_env(ConfigReader(&env, "env", building_origin()),
                                             ConfigReader(&prior, "prior", building_origin()));
  const Json facts = built.prior->describe();
  REQUIRE(facts["gain"].size() == 2);
  REQUIRE(facts["gain"][0].size() == 6);
  const MatrixXd K = gain_of(facts["gain"]);

  // The documented defaults on the assumed model: Q = blockdiag(5 K, M), R = 100 / mean(diag K).
  const Matrices m = wrong_chung();
  MatrixXd Q = MatrixXd::Zero(6, 6);
  Q.topLeftCorner(3, 3) = 5.0 * m.K;
  Q.bottomRightCorner(3, 3) = m.M;
  const double r = 100.0 / (m.K.trace() / 3.0);
  const MatrixXd R = r * MatrixXd::Identity(2, 2);
  REQUIRE(prior["R"].is_number());
  CHECK(prior["R"].get<double>() == Approx(r).epsilon(1e-14));
  const MatrixXd echoed_Q = gain_of(prior["Q"]);
  CHECK(relative(echoed_Q, Q) < 1e-14);

  const MatrixXd A = state_matrix(m), B = force_input(m, two_tendon_influence());
  const MatrixXd P = care(A, B, Q, R);
  const MatrixXd reference = R.inverse() * B.transpose() * P;
  // This file's P solves the CARE.
  const MatrixXd residual = A.transpose() * P + P * A - P * B * R.inverse() * B.transpose() * P + Q;
  CHECK(residual.cwiseAbs().maxCoeff() < 1e-9 * Q.cwiseAbs().maxCoeff());
  INFO("K =\n" << K << "\nreference =\n" << reference);
  CHECK(relative(K, reference) < 1e-8);

  // The optimality conditions on the design itself: A - B K is stable, and the cost-to-go of K
  // (the Lyapunov P of its closed loop) solves the CARE and gives K back as R⁻¹ Bᵀ P.
  const MatrixXd closed = A - B * K;
  const Eigen::VectorXcd poles = closed.eigenvalues();
  for (int i = 0; i < poles.size(); ++i) CHECK(poles(i).real() < 0);
  const MatrixXd cost_to_go = lyapunov(closed, Q + K.transpose() * R * K);
  const MatrixXd care_residual = A.transpose() * cost_to_go + cost_to_go * A -
                                 cost_to_go * B * R.inverse() * B.transpose() * cost_to_go + Q;
  CHECK(care_residual.cwiseAbs().maxCoeff() < 1e-7 * Q.cwiseAbs().maxCoeff());
  CHECK(relative(R.inverse() * B.transpose() * cost_to_go, K) < 1e-7);
  CHECK(facts["residual"].get<double>() <= 1e-8);

  // The assumed closed loop reported is the one of u = -α K x (α = 1 by default).
  const Json reported = facts["assumed_closed_loop_eigenvalues"];
  REQUIRE(reported.size() == 6);
  double reported_sum = 0;
  for (const Json& pair : reported) reported_sum += pair[0].get<double>();
  CHECK(reported_sum == Approx(closed.trace()).epsilon(1e-9));
}

TEST_CASE("an explicit 2 x 2n gain acts as u = -alpha K x on the building's state") {
  const MatrixXd K = (MatrixXd(2, 6) << 1.5e5, -4e4, 2e4, 3e3, -500.0, 800.0,  //
                      -3e4, -6e4, 9e4, 100.0, -2e3, 4e3)
                         .finished();
  Json gain = Json::array();
  for (int j = 0; j < 2; ++j) {
    Json row = Json::array();
    for (int i = 0; i < 6; ++i) row.push_back(K(j, i));
    gain.push_back(row);
  }
  const double alpha = 0.7;
  ControlledEnv built = build_controlled_env(
      two_tendon_env(), {{"type", "lqr"}, {"alpha", alpha}, {"gain", gain}}, building_origin());
  const Prior& prior = *built.prior;
  const VectorXd x = (VectorXd(6) << 1e-3, -2e-3, 5e-4, 0.03, -0.01, 0.02).finished();
  VectorXd u(2);
  prior.act(x.data(), u.data());
  const VectorXd expected = -alpha * K * x;
  CHECK(u(0) == Approx(expected(0)).epsilon(1e-14));
  CHECK(u(1) == Approx(expected(1)).epsilon(1e-14));
  // linear_gain() is α K, row-major.
  const std::vector<double> linear = prior.linear_gain();
  REQUIRE(linear.size() == 12);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 6; ++i) CHECK(linear[j * 6 + i] == Approx(alpha * K(j, i)).epsilon(1e-15));
  }
  CHECK(gain_of(prior.describe()["gain"]) == K);
}

TEST_CASE("the shield's one-step prediction takes over exactly above the trigger on a building") {
  // A state and an action of the RL part; the predicted peak p (this file's own ZOH step of the
  // fallback's assumed model) sets the limit just above and just below trigger x limit = p.
  const double trigger = 0.8, dt = 0.02;
  const VectorXd x = (VectorXd(6) << 1e-4, -5e-5, 2e-4, 2e-3, -1e-3, 3e-3).finished();
  const double ground = 0.3;
  const Json designed = {{"type", "lqr"}, {"assumed_model", kWrongChung}};
  const OneStep model(wrong_chung(), two_tendon_influence(), dt);

  // `fallback` predicts with its own assumed model, or with safety.supervisor.model when it has
  // none (an explicit gain).
  const auto run = [&](const std::string& response, const Json& prior, const float(&action)[2],
                       const Json& fallback = Json()) {
    const Json used = fallback.is_null() ? designed : fallback;
    INFO("response " << response << ", prior " << prior.dump() << ", fallback " << used.dump());
    // The fallback's own forces on x, from the same prior block built apart.
    VectorXd fallback_force(2);
    build_controlled_env(two_tendon_env(), used, building_origin())
        .prior->act(x.data(), fallback_force.data());
    // The guiding prior's force joins the RL part in the candidate forces.
    VectorXd guiding = VectorXd::Zero(2);
    ControlledEnv probe = build_controlled_env(two_tendon_env(), prior, building_origin());
    if (!probe.prior->is_zero()) probe.prior->act(x.data(), guiding.data());
    const VectorXd candidate = guiding + (VectorXd(2) << action[0], action[1]).finished();
    const double p = model.peak(response, x, candidate, ground);
    const double free = model.peak(response, x, VectorXd::Zero(2), ground);
    INFO("predicted " << p << " (free " << free << ")");
    REQUIRE(free < 0.9 * p);  // the action is what crosses the trigger

    for (const double side : {1.0 + 1e-6, 1.0 - 1e-6}) {
      const double limit = side * p / trigger;
      INFO("limit " << limit);
      Json safety = {{"limit", {{"response", response}, {"value", limit}}},
                     {"supervisor",
                      {{"trigger", trigger},
                       {"release", 0.5},
                       {"hold", 5},
                       {"predict", true},
                       {"fallback", used}}}};
      if (!fallback.is_null()) safety["supervisor"]["model"] = kWrongChung;
      auto setup = shield_setup(two_tendon_env(), prior, safety);
      // The default prediction model is the fallback's assumed model, echoed.
      const Json& echoed = setup->doc.root["safety"]["supervisor"]["model"];
      CHECK(echoed["path"] == kWrongChung["path"]);
      CHECK(echoed["scale"]["stiffness"] == 1.3);
      CHECK(echoed["scale"]["damping"] == 0.5);
      SafetyShield& shield = *setup->shield;
      const auto& names = setup->controlled.env->signal_names();
      shield.begin_episode(1, 0.0, signals_with(names, {{"ground_acc", ground}}), to_vector(x));
      CHECK(shield.episode().limit == limit);
      float shaped[2] = {action[0], action[1]};
      const bool own = shield.shape(shaped);
      if (side > 1.0) {
        CHECK(own);
        CHECK_FALSE(shield.supervising());
        CHECK(shaped[0] == action[0]);
        CHECK(shaped[1] == action[1]);
        continue;
      }
      CHECK_FALSE(own);
      CHECK(shield.supervising());
      CHECK(shield.episode().interventions == 1);
      // The applied forces (RL part + guiding prior) are the fallback's, scaled by the largest
      // weight in [0, 1] predicted to keep every floor below the trigger.
      const VectorXd total = guiding + (VectorXd(2) << shaped[0], shaped[1]).finished();
      const double w = total.dot(fallback_force) / fallback_force.squaredNorm();
      INFO("fallback " << fallback_force.transpose() << ", weight " << w);
      CHECK(w >= 0.0);
      CHECK(w <= 1.0 + 1e-6);
      CHECK((total - w * fallback_force).cwiseAbs().maxCoeff() <=
            1e-5 * fallback_force.cwiseAbs().maxCoeff() + 1e-3);
      const double threshold = trigger * limit;
      const double scaled = model.peak(response, x, w * fallback_force, ground);
      CHECK(scaled <= threshold * (1 + 1e-5));
      if (w < 1.0 - 1e-6) CHECK(scaled == Approx(threshold).epsilon(1e-5));
      if (model.peak(response, x, fallback_force, ground) <= threshold) CHECK(w > 1.0 - 1e-6);
    }
  };
  const Json zero = zero_prior();
  const Json guiding = {{"type", "lqr"},
                        {"gain", {{2e4, 0, 0, 300, 0, 0}, {0, -1e4, 1e4, 0, -200, 200}}}};
  SECTION("abs_acc, unguided") { run("abs_acc", zero, {1500.0f, -1000.0f}); }
  SECTION("abs_acc, guided") { run("abs_acc", guiding, {1500.0f, -1000.0f}); }
  SECTION("drift") { run("drift", zero, {-2000.0f, 1800.0f}); }
  SECTION("displacement") { run("displacement", zero, {2000.0f, 2000.0f}); }
  SECTION("abs_acc, a strong fallback scaled down to the trigger") {
    // F = -G x ≈ (-2000, -3000) N would alone push floor 1 past the trigger.
    const Json strong = {{"type", "lqr"}, {"gain", {{0, 0, 0, 1e6, 0, 0}, {0, 0, 0, 0, 0, -1e6}}}};
    VectorXd force(2);
    build_controlled_env(two_tendon_env(), strong, building_origin())
        .prior->act(x.data(), force.data());
    REQUIRE(model.peak("abs_acc", x, force, ground) > 1.5);
    run("abs_acc", zero, {1500.0f, -1000.0f}, strong);
  }
}

TEST_CASE(
    "the shield watches every floor's abs_acc or drift, or the roof's x, and tracks the limit") {
  const Json fallback = {{"type", "lqr"}, {"assumed_model", kWrongChung}};
  const auto measured = [&](const std::string& response) {
    const Json safety = {
        {"limit", {{"response", response}, {"value", 1.0}}},
        {"supervisor",
         {{"trigger", 0.8}, {"release", 0.5}, {"predict", false}, {"fallback", fallback}}}};
    return shield_setup(two_tendon_env(), zero_prior(), safety);
  };
  const std::vector<double> rest(6, 0.0);
  const auto names_of = [](const ShieldSetup& s) { return s.controlled.env->signal_names(); };

  SECTION("abs_acc: the worst floor, not the roof") {
    auto setup = measured("abs_acc");
    SafetyShield& shield = *setup->shield;
    const auto names = names_of(*setup);
    CHECK(shield.options().response_signals(names) ==
          std::vector<std::string>{"abs_acc.1", "abs_acc.2", "abs_acc.3"});
    shield.begin_episode(1, 0.0, signals_with(names, {}), rest);
    shield.observe(
        signals_with(
            names, {{"abs_acc.1", 0.3}, {"abs_acc.2", -0.7}, {"abs_acc.3", 0.2}, {"abs_acc", 0.2}}),
        rest);
    CHECK(shield.episode().peak_response == 0.7);
    CHECK_FALSE(shield.supervising());
    shield.observe(signals_with(names, {{"abs_acc.1", -1.2}, {"abs_acc", 0.1}}), rest);
    CHECK(shield.episode().peak_response == 1.2);
    CHECK(shield.episode().steps_above_limit == 1);
    CHECK(shield.supervising());
    CHECK(shield.episode().steps == 2);
  }
  SECTION("drift: every storey's") {
    auto setup = measured("drift");
    SafetyShield& shield = *setup->shield;
    const auto names = names_of(*setup);
    CHECK(shield.options().response_signals(names) ==
          std::vector<std::string>{"drift.1", "drift.2", "drift.3"});
    shield.begin_episode(1, 0.0, signals_with(names, {}), rest);
    // Large displacements and accelerations do not count; only the drifts.
    shield.observe(signals_with(names, {{"drift.1", 0.1},
                                        {"drift.2", -0.75},
                                        {"drift.3", 0.4},
                                        {"x", 5.0},
                                        {"abs_acc.1", 50.0}}),
                   rest);
    CHECK(shield.episode().peak_response == 0.75);
    CHECK_FALSE(shield.supervising());
    shield.observe(signals_with(names, {{"drift.3", 1.5}}), rest);
    CHECK(shield.episode().peak_response == 1.5);
    CHECK(shield.episode().steps_above_limit == 1);
    CHECK(shield.supervising());
  }
  SECTION("displacement: the roof's") {
    auto setup = measured("displacement");
    SafetyShield& shield = *setup->shield;
    const auto names = names_of(*setup);
    CHECK(shield.options().response_signals(names) == std::vector<std::string>{"x"});
    shield.begin_episode(1, 0.0, signals_with(names, {}), rest);
    shield.observe(signals_with(names, {{"x.1", 3.0}, {"x.3", -0.5}, {"x", -0.5}}), rest);
    CHECK(shield.episode().peak_response == 0.5);
    CHECK_FALSE(shield.supervising());
    shield.observe(signals_with(names, {{"x.3", 0.9}, {"x", 0.9}}), rest);
    CHECK(shield.supervising());
    CHECK(shield.episode().steps_above_limit == 0);
    CHECK(shield.episode().peak_response == 0.9);
  }
}

TEST_CASE("guidedrl run trains a supervised building run that stays below the limit") {
  TempDir dir;
  const Json record = {{"type", "record"},
                       {"path", "builtin:paper_like_train"},
                       {"interpolation", "hold"},
                       {"time_scale", 0.7124}};
  const Json config = {
      {"seed", 0},
      {"env",
       {{"type", "building"},
        {"structure", {{"path", "builtin:three_storey_chung"}}},
        {"actuators", {{1, 0, 0}}},
        {"dt", 0.01425},
        {"steps", 400},
        {"cost", {{"displacement", 1.0}, {"abs_acc", 0.01}, {"force", 3.3e-7}, {"of", "roof"}}},
        {"ground_motion", record}}},
      {"prior", {{"type", "zero"}}},
      {"agent",
       {{"type", "lac"},
        {"action_scale", 2000.0},
        {"observation_normalization", "running"},
        {"batch_size", 64},
        {"actor", {{"widths", {32, 32}}}},
        {"critic", {{"widths", {32, 32}}}}}},
      {"train", {{"episodes", 1}, {"learning_starts", 300}}},
      {"safety",
       {{"limit", {{"response", "abs_acc"}, {"fraction_of_uncontrolled", 1.0}}},
        {"supervisor",
         {{"trigger", 0.7},
          {"release", 0.5},
          {"hold", 25},
          {"alpha", 0.5},
          {"predict", true},
          {"fallback", {{"type", "lqr"}, {"assumed_model", kWrongChung}}}}}}},
      {"test",
       {{"records",
         {{{"name", "paper_like_test"},
           {"type", "record"},
           {"path", "builtin:paper_like_test"},
           {"interpolation", "hold"},
           {"time_scale", 0.7124}}}}}}};
  write_text(dir.file("config.json"), config.dump());
  const CommandResult r =
      run_guidedrl("run " + dir.file("config.json") + " --out " + dir.file("run"));
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const Json summary = read_json(dir.file("run/summary.json"));
  CHECK(summary["status"] == "ok");
  CHECK(summary["safety"]["steps_above_limit"] == 0);
  CHECK(summary["safety"]["limit"]["response"] == "abs_acc");
  // The supervisor took control at least once, so the limit was kept by it.
  CHECK(summary["safety"]["supervisor_interventions"].get<int>() >= 1);
  const Json& test = summary["test"]["paper_like_test"];
  REQUIRE(test.contains("criteria"));
  for (const char* name : {"peak_drift_ratio", "peak_floor_abs_acceleration", "peak_base_shear"}) {
    INFO(name);
    CHECK(test["criteria"][name]["value"].get<double>() > 0);
    CHECK(test["criteria"][name]["normalized"].is_number());
    CHECK(test["uncontrolled"]["criteria"][name]["normalized"] == 1.0);
  }
}

TEST_CASE("guidedrl bench env times a building config") {
  const CommandResult r =
      run_guidedrl("bench env --config " + std::string(GUIDEDRL_SOURCE_DIR) +
                   "/experiments/configs/buildings/bench/three_storey_linear.json "
                   "--seconds 0.2");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const Json report = Json::parse(r.out);
  CHECK(report["steps_per_s"].get<double>() > 0);
  CHECK(report["env"]["type"] == "building");
}
