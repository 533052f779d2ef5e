// A building's actuators, sensors, observation and criteria against solutions that share no code
// with the env: the lag's closed form and this file's own Dormand-Prince integration of the
// structure it drives, this file's own zero-order-hold discretisation for delayed forces, the
// saturation formula, the statistics of the sensor noise, the prior's gain times Env::state(),
// and the benchmark criteria recomputed from the floor signals and the structure's matrices.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <unsupported/Eigen/MatrixFunctions>

#include "building_test_support.h"
#include "envs/integrators.h"

using namespace guidedrl;
using namespace guidedrl::testing;

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kGravity = 9.80665;

// One episode step by step: [0] is the reset, [k] the state after step k.
struct Recorded {
  std::vector<std::string> names;
  std::vector<std::vector<float>> observations;
  std::vector<std::vector<double>> signals;
  std::vector<std::vector<double>> states;  // Env::state()
  std::vector<std::vector<float>> actions;  // [k] the action of step k + 1

  int index(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::runtime_error("no signal " + name);
    return static_cast<int>(it - names.begin());
  }
  double at(const std::string& name, size_t k) const { return signals[k][index(name)]; }
  size_t steps() const { return signals.size() - 1; }
};

// The action of step k (1-based) written into action[0..m).
using StepAction = std::function<void(int k, float* action)>;

Recorded record_episode(Env& env, uint64_t seed, const StepAction& act) {
  Recorded r;
  r.names = env.signal_names();
  r.observations.push_back(env.reset(seed));
  r.signals.push_back(env.reset_signals());
  r.states.push_back(env.state());
  std::vector<float> action(env.action_dim(), 0.0f);
  for (int k = 1; k <= env.max_episode_steps(); ++k) {
    act(k, action.data());
    r.actions.push_back(action);
    const Step& step = env.step(action.data());
    r.observations.push_back(step.observation);
    r.signals.push_back(step.info.signals);
    r.states.push_back(env.state());
    if (step.terminated || step.truncated) break;
  }
  return r;
}

struct Built {
  ControlledEnv controlled;
  Env& env() { return *controlled.env; }
};

Built build(const Json& env, const Json& prior = zero_prior()) {
  return {build_controlled_env(env, prior, building_origin())};
}

Json quiet_record(const TempDir& dir, int steps, double dt) {
  return csv_record(dir, "quiet", std::vector<double>(steps + 2, 0.0), dt, "hold");
}

const Json kPaperLikeTest = {
    {"type", "record"}, {"path", "builtin:paper_like_test"}, {"interpolation", "hold"}};

const Json kChung = {{"path", "builtin:three_storey_chung"}};

// Two actuators on the Chung building: a tendon at floor 1 and one across storey 3.
const Json kTwoTendons = {{1.0, 0.0, 0.0}, {0.0, -1.0, 1.0}};

MatrixXd two_tendon_influence() {
  MatrixXd B(3, 2);
  B << 1, 0, 0, -1, 0, 1;
  return B;
}

// A two-storey shear chain with storey dampers, and its matrices as this file assembles them.
const Json kTwoStoreys = {{"storeys",
                           {{{"mass", 120.0}, {"stiffness", 5.0e4}, {"damping", 60.0}},
                            {{"mass", 90.0}, {"stiffness", 3.5e4}, {"damping", 40.0}}}}};

Matrices two_storey_matrices() {
  Matrices m;
  m.M = MatrixXd::Zero(2, 2);
  m.M.diagonal() << 120.0, 90.0;
  m.K.resize(2, 2);
  m.K << 8.5e4, -3.5e4, -3.5e4, 3.5e4;
  m.C.resize(2, 2);
  m.C << 100.0, -40.0, -40.0, 40.0;
  return m;
}

// [q; q'] after each step, from the x.k and v.k signals ([0] the reset).
std::vector<VectorXd> trajectory(const Recorded& r, int n) {
  std::vector<VectorXd> out;
  for (size_t k = 0; k < r.signals.size(); ++k) {
    VectorXd y(2 * n);
    for (int i = 0; i < n; ++i) {
      y(i) = r.at("x." + std::to_string(i + 1), k);
      y(n + i) = r.at("v." + std::to_string(i + 1), k);
    }
    out.push_back(y);
  }
  return out;
}

// max_k |a_k - b_k| over max_k |b_k|, separately for displacements and velocities.
std::pair<double, double> relative_errors(const std::vector<VectorXd>& a,
                                          const std::vector<VectorXd>& b) {
  REQUIRE(a.size() == b.size());
  const int n = static_cast<int>(b[0].size() / 2);
  double ex = 0, ev = 0, px = 0, pv = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    ex = std::max(ex, (a[k].head(n) - b[k].head(n)).cwiseAbs().maxCoeff());
    ev = std::max(ev, (a[k].tail(n) - b[k].tail(n)).cwiseAbs().maxCoeff());
    px = std::max(px, b[k].head(n).cwiseAbs().maxCoeff());
    pv = std::max(pv, b[k].tail(n).cwiseAbs().maxCoeff());
  }
  REQUIRE(px > 0);
  REQUIRE(pv > 0);
  return {ex / px, ev / pv};
}

// The floors' absolute accelerations M⁻¹ (B f - C q' - K q) (no ground motion).
VectorXd floor_accelerations(const Matrices& m, const MatrixXd& B, const VectorXd& y,
                             const VectorXd& f) {
  const int n = static_cast<int>(m.M.rows());
  return m.M.ldlt().solve(B * f - m.C * y.tail(n) - m.K * y.head(n));
}

// This file's own exact step of x' = A x + Bf f (f held) over dt: exp of [[A, Bf], [0, 0]] dt.
struct Zoh {
  MatrixXd Ad, Bd;
};

Zoh zoh_of(const Matrices& m, const MatrixXd& B, double dt) {
  const int n = static_cast<int>(m.M.rows()), a = static_cast<int>(B.cols());
  MatrixXd augmented = MatrixXd::Zero(2 * n + a, 2 * n + a);
  augmented.block(0, n, n, n).setIdentity();
  augmented.block(n, 0, n, n) = -m.M.ldlt().solve(m.K);
  augmented.block(n, n, n, n) = -m.M.ldlt().solve(m.C);
  augmented.block(n, 2 * n, n, a) = m.M.ldlt().solve(B);
  const MatrixXd e = (augmented * dt).exp();
  return {e.topLeftCorner(2 * n, 2 * n), e.topRightCorner(2 * n, a)};
}

std::string message_of(const Json& env, const Json& prior = zero_prior()) {
  return input_error_of([&] { build(env, prior); });
}

void check_one_line(const std::string& message) {
  INFO(message);
  CHECK(message != "(accepted)");
  CHECK(message.find('\n') == std::string::npos);
}

}  // namespace

TEST_CASE("a lagged actuator's force is u (1 - exp(-t / tau)) and drives the structure") {
  // Under zero ground motion and a constant command u from t = 0 the lag τ f' = u - f has the
  // closed form f(t) = u (1 - e^(-t/τ)); the structure's response is this file's own
  // Dormand-Prince integration of M q'' + C q' + K q = b f(t) with that closed form.
  TempDir dir;
  const double dt = 0.01, tau = 0.05;
  const float u = 80.0f;
  const int steps = 150;
  Json env = building_env(kTwoStoreys, quiet_record(dir, steps, dt), steps, dt);
  env["actuators"] = {{{"influence", {1.0, 0.0}}, {"lag", tau}}};
  const Matrices m = two_storey_matrices();
  const MatrixXd B = (MatrixXd(2, 1) << 1.0, 0.0).finished();
  const auto force = [&](double t) { return u * (1.0 - std::exp(-t / tau)); };

  DormandPrinceOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-14;
  options.max_steps = 1000000;
  DormandPrinceSolver<VectorXd> solver(options);
  const auto rhs = [&](double t, const VectorXd& y, VectorXd& dy) {
    dy.resize(4);
    dy.head(2) = y.tail(2);
    dy.tail(2) = floor_accelerations(m, B, y, VectorXd::Constant(1, force(t)));
  };
  std::vector<VectorXd> reference = {VectorXd::Zero(4)};
  VectorXd y = VectorXd::Zero(4);
  for (int k = 0; k < steps; ++k) {
    REQUIRE(solver.integrate(rhs, k * dt, (k + 1) * dt, y));
    reference.push_back(y);
  }

  const auto check = [&](const Json& integrator, double tolerance) {
    INFO(integrator.dump());
    env["integrator"] = integrator;
    Built built = build(env);
    const Recorded r = record_episode(built.env(), 0, [&](int, float* a) { a[0] = u; });
    REQUIRE(r.steps() == static_cast<size_t>(steps));
    double force_error = 0;
    for (int k = 1; k <= steps; ++k) {
      force_error = std::max(force_error, std::abs(r.at("force.1", k) - force(k * dt)));
      CHECK(r.at("force_rl.1", k) == u);
      CHECK(r.at("force", k) == r.at("force.1", k));
    }
    CHECK(force_error <= tolerance * u);
    // The lag is visible: after one time constant the force is 63 % of the command.
    CHECK(r.at("force.1", 5) == Approx(u * (1 - std::exp(-1.0))).epsilon(tolerance));
    const std::vector<VectorXd> env_states = trajectory(r, 2);
    const auto [ex, ev] = relative_errors(env_states, reference);
    CHECK(ex < 20 * tolerance);
    CHECK(ev < 20 * tolerance);
    // The floors' accelerations at each step end follow from the state and the applied force.
    double acc_error = 0, acc_peak = 0;
    for (int k = 1; k <= steps; ++k) {
      const VectorXd a =
          floor_accelerations(m, B, env_states[k], VectorXd::Constant(1, r.at("force.1", k)));
      for (int i = 0; i < 2; ++i) {
        acc_error =
            std::max(acc_error, std::abs(r.at("abs_acc." + std::to_string(i + 1), k) - a(i)));
        acc_peak = std::max(acc_peak, std::abs(a(i)));
      }
    }
    CHECK(acc_error <= 1e-9 * acc_peak);
  };
  check({{"type", "exact"}}, 1e-10);
  check({{"type", "dopri5"}, {"rtol", 1e-10}, {"atol", 1e-14}}, 1e-8);
  check({{"type", "rk4"}, {"substeps", 10}}, 1e-7);
}

TEST_CASE("delayed actuators apply the command of delay_steps steps before, each its own") {
  TempDir dir;
  const double dt = 0.02;
  const int steps = 120;

  SECTION("two actuators with delays 2 and 5 drive the structure with the delayed commands") {
    Json env = building_env(kChung, quiet_record(dir, steps, dt), steps, dt);
    env["actuators"] = {{{"influence", {1.0, 0.0, 0.0}}, {"delay_steps", 2}},
                        {{"influence", {0.0, -1.0, 1.0}}, {"delay_steps", 5}}};
    Built built = build(env);
    const Recorded r = record_episode(built.env(), 0, [](int k, float* a) {
      a[0] = static_cast<float>(300.0 * std::sin(0.37 * k) + 100.0);
      a[1] = static_cast<float>(-250.0 * std::cos(0.23 * k));
    });
    REQUIRE(r.steps() == static_cast<size_t>(steps));
    const int delay[2] = {2, 5};
    const auto command = [&](int j, int k) {
      return k >= 1 ? static_cast<double>(r.actions[k - 1][j]) : 0.0;
    };
    for (int k = 1; k <= steps; ++k) {
      for (int j = 0; j < 2; ++j) {
        INFO("step " << k << ", actuator " << j + 1);
        const std::string id = std::to_string(j + 1);
        CHECK(r.at("force_rl." + id, k) == command(j, k));
        CHECK(r.at("force." + id, k) == command(j, k - delay[j]));
      }
    }
    // The structure moves under the delayed forces: this file's own ZOH steps.
    const Matrices m = builtin_matrices("three_storey_chung");
    const MatrixXd B = two_tendon_influence();
    const Zoh zoh = zoh_of(m, B, dt);
    std::vector<VectorXd> reference = {VectorXd::Zero(6)};
    for (int k = 1; k <= steps; ++k) {
      const VectorXd f = (VectorXd(2) << command(0, k - 2), command(1, k - 5)).finished();
      reference.push_back(zoh.Ad * reference.back() + zoh.Bd * f);
    }
    const auto [ex, ev] = relative_errors(trajectory(r, 3), reference);
    CHECK(ex < 1e-10);
    CHECK(ev < 1e-10);
  }

  SECTION("a delay before a lag: the lag's closed form starts d steps late") {
    const double tau = 0.04;
    const float u = 150.0f;
    // A record sampled four times finer than the control step splits each step into pieces.
    const Json fine =
        csv_record(dir, "fine", std::vector<double>(4 * steps + 2, 0.0), dt / 4, "linear");
    Json env = building_env(kChung, fine, steps, dt);
    env["actuators"] = {{{"influence", {1.0, 0.0, 0.0}}, {"delay_steps", 3}, {"lag", tau}}};
    Built built = build(env);
    // A first episode leaves the delay line full and the actuator loaded; the next starts empty.
    record_episode(built.env(), 0, [&](int, float* a) { a[0] = -3 * u; });
    const Recorded r = record_episode(built.env(), 0, [&](int, float* a) { a[0] = u; });
    for (int k = 1; k <= steps; ++k) {
      INFO("step " << k);
      const double expected = k <= 3 ? 0.0 : u * (1.0 - std::exp(-(k - 3) * dt / tau));
      CHECK(r.at("force.1", k) == Approx(expected).margin(1e-10 * u));
    }
  }

  SECTION("delay_steps is at most 1000") {
    Json env = building_env(kChung, kPaperLikeTest, 10, dt);
    env["actuators"] = {{{"influence", {1.0, 0.0, 0.0}}, {"delay_steps", 1000}}};
    CHECK(message_of(env) == "(accepted)");
    env["actuators"][0]["delay_steps"] = 1001;
    const std::string message = message_of(env);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.actuators.0.delay_steps = 1001"));
  }
}

TEST_CASE("the applied force is the saturated sum of the RL part and the prior's force") {
  // force.j = clamp(force_rl.j + force_prior.j, -L_j, L_j), with force_rl.j the action and
  // force_prior.j = -α K_j [q; q'] on the state before the step (unsaturated parts).
  const MatrixXd K = (MatrixXd(2, 6) << 3e4, -1e4, 5e3, 900, 300, 100,  //
                      -2e3, -1.5e4, 2.5e4, 50, -400, 700)
                         .finished();
  const double alpha = 0.5;
  Json gain = Json::array();
  for (int j = 0; j < 2; ++j) {
    Json row = Json::array();
    for (int i = 0; i < 6; ++i) row.push_back(K(j, i));
    gain.push_back(row);
  }
  const Json prior = {{"type", "lqr"}, {"alpha", alpha}, {"gain", gain}};
  Json env = building_env(kChung, kPaperLikeTest, 400);
  env["actuators"] = kTwoTendons;

  const auto run_and_check = [&](const Json& env_json, const double(&limit)[2]) {
    Built built = build(env_json, prior);
    const Recorded r = record_episode(built.env(), 0, [](int k, float* a) {
      a[0] = static_cast<float>(400.0 * std::sin(0.11 * k));
      a[1] = static_cast<float>(-350.0 * std::sin(0.07 * k + 1.0));
    });
    REQUIRE(r.steps() == 400);
    int saturated[2] = {0, 0}, free[2] = {0, 0};
    double prior_error = 0, prior_peak = 0;
    for (size_t k = 1; k <= r.steps(); ++k) {
      const VectorXd previous = VectorXd::Map(r.states[k - 1].data(), 6);
      const VectorXd expected_prior = -alpha * K * previous;
      for (int j = 0; j < 2; ++j) {
        INFO("step " << k << ", actuator " << j + 1);
        const std::string id = std::to_string(j + 1);
        const double rl = r.at("force_rl." + id, k), p = r.at("force_prior." + id, k);
        CHECK(rl == r.actions[k - 1][j]);
        prior_error = std::max(prior_error, std::abs(p - expected_prior(j)));
        prior_peak = std::max(prior_peak, std::abs(expected_prior(j)));
        const double sum = rl + p;
        CHECK(r.at("force." + id, k) == std::clamp(sum, -limit[j], limit[j]));
        ++(std::abs(sum) > limit[j] ? saturated : free)[j];
      }
      CHECK(r.at("force", k) == r.at("force.1", k));
      CHECK(r.at("force_prior", k) == r.at("force_prior.1", k));
    }
    CHECK(prior_error <= 1e-12 * prior_peak);
    // Both sides of each limit are exercised.
    for (int j = 0; j < 2; ++j) {
      CHECK(saturated[j] > 20);
      CHECK(free[j] > 20);
    }
  };

  SECTION("per actuator") {
    Json e = env;
    e["actuators"] = {{{"influence", {1.0, 0.0, 0.0}}, {"force_limit", 300.0}},
                      {{"influence", {0.0, -1.0, 1.0}}, {"force_limit", 200.0}}};
    run_and_check(e, {300.0, 200.0});
  }
  SECTION("env.force_limit as one number") {
    Json e = env;
    e["force_limit"] = 250.0;
    run_and_check(e, {250.0, 250.0});
  }
  SECTION("env.force_limit as a list") {
    Json e = env;
    e["force_limit"] = {300.0, 200.0};
    run_and_check(e, {300.0, 200.0});
  }
  SECTION("limits in two places or a list of the wrong length are one line") {
    Json e = env;
    e["actuators"] = {{{"influence", {1.0, 0.0, 0.0}}, {"force_limit", 300.0}}, {0.0, -1.0, 1.0}};
    e["force_limit"] = 250.0;
    std::string message = message_of(e, prior);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.force_limit = 250.0") &&
                            Catch::Contains("env.actuators.0 has its own force_limit"));
    e = env;
    e["force_limit"] = {300.0, 200.0, 100.0};
    message = message_of(e, prior);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.force_limit = [300.0,200.0,100.0]") &&
                            Catch::Contains("has 3 limits for 2 actuators"));
  }
}

TEST_CASE("quantised sensors observe multiples of the step; noisy ones Gaussian noise of sigma") {
  // One tendon, an explicit-gain prior (so that the observation has a prior column) and the
  // paper-like record; one step of history, so that observation i is signal i.
  const std::vector<double> gain = {2e4, -8e3, 3e3, 800.0, 200.0, -100.0};
  const Json prior = {{"type", "lqr"}, {"gain", gain}};
  Json env = building_env(kChung, kPaperLikeTest, 1000);
  env["observation"] = {{"history", 1}};
  const auto act = [](int k, float* a) { a[0] = static_cast<float>(20.0 * std::sin(0.1 * k)); };
  const auto run = [&](const Json& e, uint64_t seed) {
    Built built = build(e, prior);
    REQUIRE(built.env().observation_dim() == 4);  // abs_acc, ground_acc, force_rl.1, force_prior.1
    return record_episode(built.env(), seed, act);
  };
  // The true value of each observed signal: the prior's column is its force on the current state.
  const auto truth = [&](const Recorded& r, size_t k) {
    double prior_force = 0;
    for (int i = 0; i < 6; ++i) prior_force -= gain[i] * r.states[k][i];
    return std::vector<double>{r.at("abs_acc", k), r.at("ground_acc", k), r.at("force_rl.1", k),
                               prior_force};
  };
  const Recorded clean = run(env, 7);

  SECTION("quantization") {
    const double step = 0.25;  // a power of two: its multiples are exact in float
    Json e = env;
    e["sensors"] = {{"quantization", step}};
    const Recorded r = run(e, 7);
    int nonzero = 0;
    for (size_t k = 0; k <= r.steps(); ++k) {
      const std::vector<double> t = truth(r, k);
      for (int i = 0; i < 4; ++i) {
        INFO("step " << k << ", column " << i);
        const double observed = r.observations[k][i];
        CHECK(std::fmod(observed, step) == 0.0);
        CHECK(std::abs(observed - t[i]) <= step / 2 + 1e-9);
        if (i < 3) CHECK(observed == static_cast<float>(step * std::round(t[i] / step)));
        nonzero += observed != 0.0;
      }
    }
    CHECK(nonzero > 1000);
    // The signals and the state (which the prior acts on) stay exact.
    CHECK(r.signals == clean.signals);
    CHECK(r.states == clean.states);
  }

  SECTION("noise") {
    const double sigma = 0.05;
    Json e = env;
    e["sensors"] = {{"noise", sigma}};
    const Recorded r = run(e, 7);
    double sum = 0, sum_squares = 0;
    long count = 0;
    for (size_t k = 0; k <= r.steps(); ++k) {
      const std::vector<double> t = truth(r, k);
      for (int i = 0; i < 4; ++i) {
        const double error = r.observations[k][i] - t[i];
        sum += error, sum_squares += error * error, ++count;
      }
    }
    const double mean = sum / count;
    const double sd = std::sqrt((sum_squares - count * mean * mean) / (count - 1));
    INFO("mean " << mean << ", sd " << sd << " over " << count);
    CHECK(count == 4004);
    CHECK(sd == Approx(sigma).epsilon(0.04));
    CHECK(std::abs(mean) < 4 * sigma / std::sqrt(static_cast<double>(count)));
    // The episode replays exactly from its seed; another seed draws other noise.
    CHECK(run(e, 7).observations == r.observations);
    Built reused = build(e, prior);
    record_episode(reused.env(), 8, act);
    CHECK(record_episode(reused.env(), 7, act).observations == r.observations);
    const Recorded other = run(e, 8);
    int differing = 0;
    for (size_t k = 0; k <= r.steps(); ++k) differing += other.observations[k] != r.observations[k];
    CHECK(differing > 990);
    // The signals and the state stay noise-free.
    CHECK(r.signals == clean.signals);
    CHECK(r.states == clean.states);
    CHECK(other.signals == clean.signals);
  }

  SECTION("noise, then quantization") {
    Json e = env;
    e["sensors"] = {{"noise", 0.3}, {"quantization", 0.5}};
    const Recorded r = run(e, 3);
    for (size_t k = 0; k <= r.steps(); ++k) {
      for (int i = 0; i < 4; ++i) CHECK(std::fmod(r.observations[k][i], 0.5) == 0.0);
    }
    CHECK(r.signals == clean.signals);
  }
}

TEST_CASE("the observation: the paper's signals per actuator, newest first, the prior's next") {
  Json env = building_env(kChung, kPaperLikeTest, 60);
  env["actuators"] = kTwoTendons;
  const Json lqr = {{"type", "lqr"},
                    {"alpha", 0.5},
                    {"assumed_model",
                     {{"path", "builtin:three_storey_chung"},
                      {"scale", {{"stiffness", 1.3}, {"damping", 0.5}}}}}};

  SECTION("the default signals and their sizes") {
    CHECK(build(env).env().observation_dim() == 4 * 4);  // abs_acc, ground_acc, force_rl.1, .2
    CHECK(build(env, lqr).env().observation_dim() == 6 * 4);
    Json one = env;
    one.erase("actuators");
    CHECK(build(one, lqr).env().observation_dim() == 4 * 4);
    Json custom = env;
    custom["observation"] = {{"signals", {"x.1", "drift.3", "stroke.2"}}, {"history", 2}};
    Built built = build(custom, lqr);
    CHECK(built.env().observation_dim() == 3 * 2);
    const Recorded r = record_episode(built.env(), 0, [](int, float* a) { a[0] = a[1] = 0; });
    for (size_t k = 1; k <= r.steps(); ++k) {
      size_t column = 0;
      for (const char* name : {"x.1", "drift.3", "stroke.2"}) {
        INFO(name << " at step " << k);
        CHECK(r.observations[k][column] == static_cast<float>(r.at(name, k)));
        CHECK(r.observations[k][column + 1] == static_cast<float>(r.at(name, k - 1)));
        column += 2;
      }
    }
  }

  SECTION("each signal's last four values, and the prior's force on the state after the step") {
    Built built = build(env, lqr);
    const Json facts = built.controlled.prior->describe();
    REQUIRE(facts["gain"].size() == 2);
    MatrixXd K(2, 6);
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 6; ++i) K(j, i) = facts["gain"][j][i].get<double>();
    }
    const double alpha = facts["alpha"].get<double>();
    CHECK(alpha == 0.5);
    const Recorded r = record_episode(built.env(), 0, [](int k, float* a) {
      a[0] = static_cast<float>(200.0 * std::sin(0.3 * k));
      a[1] = static_cast<float>(-150.0 * std::cos(0.2 * k));
    });
    // The current values of abs_acc, ground_acc, force_rl.1, force_prior.1, force_rl.2,
    // force_prior.2 after step k (k = 0: the reset, where nothing is applied yet).
    std::vector<std::vector<double>> current;
    for (size_t k = 0; k <= r.steps(); ++k) {
      const VectorXd prior_force = -alpha * K * VectorXd::Map(r.states[k].data(), 6);
      current.push_back({r.at("abs_acc", k), r.at("ground_acc", k), r.at("force_rl.1", k),
                         prior_force(0), r.at("force_rl.2", k), prior_force(1)});
      // The force the next step adds is the one reported as its prior part.
      if (k < r.steps()) {
        CHECK(r.at("force_prior.1", k + 1) == Approx(prior_force(0)).epsilon(1e-12).margin(1e-9));
        CHECK(r.at("force_prior.2", k + 1) == Approx(prior_force(1)).epsilon(1e-12).margin(1e-9));
      }
    }
    double peak_prior = 0;
    for (size_t k = 0; k <= r.steps(); ++k) {
      for (int s = 0; s < 6; ++s) {
        for (int lag = 0; lag < 4; ++lag) {
          INFO("step " << k << ", signal " << s << ", lag " << lag);
          const double expected = static_cast<int>(k) - lag >= 0 ? current[k - lag][s] : 0.0;
          CHECK(r.observations[k][s * 4 + lag] ==
                Approx(static_cast<float>(expected)).epsilon(1e-6).margin(1e-9));
        }
      }
      peak_prior = std::max(peak_prior, std::abs(current[k][3]));
    }
    CHECK(peak_prior > 1.0);  // the prior's columns carry a force
  }

  SECTION("an unknown signal is one line naming env.observation.signals") {
    Json bad = env;
    bad["observation"] = {{"signals", {"abs_acc", "drift.4"}}};
    const std::string message = message_of(bad);
    check_one_line(message);
    CHECK_THAT(message, Catch::StartsWith("test.json: env.observation.signals = ") &&
                            Catch::Contains("drift.4"));
  }
}

TEST_CASE("the criteria: base shear from M and the floors, stroke, force over weight, drift") {
  // A controlled run and the uncontrolled copy on the same record, normalised as simulate does.
  const Json lqr = {{"type", "lqr"},
                    {"alpha", 0.5},
                    {"assumed_model",
                     {{"path", "builtin:three_storey_chung"},
                      {"scale", {{"stiffness", 1.3}, {"damping", 0.5}}}}}};
  const auto check_criteria = [](const Json& env, const Json& prior, const Matrices& m,
                                 const MatrixXd& influence, const std::vector<double>& heights) {
    ControlledEnv controlled = build_controlled_env(env, prior, building_origin());
    ControlledEnv uncontrolled = build_controlled_env(env, zero_prior(), building_origin());
    Timeseries series, free_series;
    const auto act = [k = 0](const std::vector<float>&, float* a) mutable {
      a[0] = static_cast<float>(100.0 * std::sin(0.2 * k++));
    };
    const EpisodeResult result = run_episode(*controlled.env, 0, act, &series);
    const EpisodeResult baseline = run_episode(*uncontrolled.env, 0, zero_action(), &free_series);
    Json metrics = result.response.to_json();
    Json free = baseline.response.to_json();
    normalize_criteria(metrics, free);
    normalize_criteria(free, free);
    REQUIRE(metrics.contains("criteria"));

    // The uncontrolled response normalises to exactly 1; its force is zero, so its force
    // criterion has no ratio.
    for (const auto& [name, entry] : free["criteria"].items()) {
      INFO(name);
      if (name == "peak_force_over_weight") {
        CHECK(entry["normalized"].is_null());
        CHECK(entry["value"] == 0.0);
      } else {
        CHECK(entry["normalized"] == 1.0);
      }
    }
    CHECK(free["criteria"].size() == 7);

    // This test's own criteria from the floor signals.
    const int n = static_cast<int>(m.M.rows()), a = static_cast<int>(influence.cols());
    const Episode episode{series, result};
    const auto column = [&](const std::string& family, int i) {
      return episode.column(family + "." + std::to_string(i + 1));
    };
    double base_shear = 0, stroke = 0, force = 0, drift_ratio = 0, rms_drift_ratio = 0;
    double floor_acc = 0, rms_floor_acc = 0;
    const size_t steps = series.rows.size();
    std::vector<double> drift_squares(n, 0.0), acc_squares(n, 0.0);
    for (size_t k = 0; k < steps; ++k) {
      VectorXd acc(n), q(n);
      for (int i = 0; i < n; ++i) {
        acc(i) = column("abs_acc", i)[k];
        q(i) = column("x", i)[k];
      }
      base_shear = std::max(base_shear, std::abs((m.M * acc).sum()));
      for (int j = 0; j < a; ++j) {
        stroke = std::max(stroke, std::abs(influence.col(j).dot(q)));
        force = std::max(force, std::abs(column("force", j)[k]));
      }
      for (int i = 0; i < n; ++i) {
        const double d = (q(i) - (i > 0 ? q(i - 1) : 0.0)) / heights[i];
        drift_ratio = std::max(drift_ratio, std::abs(d));
        drift_squares[i] += d * d;
        floor_acc = std::max(floor_acc, std::abs(acc(i)));
        acc_squares[i] += acc(i) * acc(i);
      }
    }
    for (int i = 0; i < n; ++i) {
      rms_drift_ratio = std::max(rms_drift_ratio, std::sqrt(drift_squares[i] / steps));
      rms_floor_acc = std::max(rms_floor_acc, std::sqrt(acc_squares[i] / steps));
    }
    const Json& c = metrics["criteria"];
    const auto value = [&](const char* name) { return c[name]["value"].get<double>(); };
    CHECK(value("peak_base_shear") == Approx(base_shear).epsilon(1e-12));
    CHECK(value("peak_stroke") == Approx(stroke).epsilon(1e-12));
    CHECK(value("peak_drift_ratio") == Approx(drift_ratio).epsilon(1e-12));
    CHECK(value("rms_drift_ratio") == Approx(rms_drift_ratio).epsilon(1e-12));
    CHECK(value("peak_floor_abs_acceleration") == Approx(floor_acc).epsilon(1e-12));
    CHECK(value("rms_floor_abs_acceleration") == Approx(rms_floor_acc).epsilon(1e-12));
    CHECK(value("peak_force_over_weight") == Approx(force / (kGravity * m.M.sum())).epsilon(1e-12));
    CHECK(force > 0);
    CHECK(c["peak_force_over_weight"]["normalized"].is_null());
    for (const char* name :
         {"peak_base_shear", "peak_stroke", "peak_drift_ratio", "rms_floor_abs_acceleration"}) {
      INFO(name);
      CHECK(c[name]["normalized"].get<double>() ==
            Approx(value(name) / free["criteria"][name]["value"].get<double>()).epsilon(1e-14));
    }
  };

  SECTION("Chung with two tendons and storey heights") {
    Json env = building_env(kChung, kPaperLikeTest, 400);
    env["actuators"] = kTwoTendons;
    env["storey_heights"] = {3.0, 3.5, 3.2};
    check_criteria(env, lqr, builtin_matrices("three_storey_chung"), two_tendon_influence(),
                   {3.0, 3.5, 3.2});
  }
  SECTION("a coupled (non-diagonal) mass matrix: base shear 1ᵀ M a and weight g 1ᵀ M 1") {
    TempDir dir;
    Matrices m;
    m.M = (MatrixXd(2, 2) << 1000.0, 100.0, 100.0, 800.0).finished();
    m.K = (MatrixXd(2, 2) << 6e5, -2.5e5, -2.5e5, 2.5e5).finished();
    m.C = (MatrixXd(2, 2) << 600.0, -200.0, -200.0, 250.0).finished();
    const auto rows = [](const MatrixXd& x) {
      return Json{{x(0, 0), x(0, 1)}, {x(1, 0), x(1, 1)}};
    };
    const std::string path = dir.file("coupled.json");
    write_text(path,
               Json{{"mass", rows(m.M)}, {"stiffness", rows(m.K)}, {"damping", rows(m.C)}}.dump());
    Json env = building_env({{"path", path}}, kPaperLikeTest, 400);
    env["storey_heights"] = 2.5;
    const Json gain = {{"type", "lqr"}, {"gain", {3e4, 1e4, 2e3, 500.0}}};
    check_criteria(env, gain, m, (MatrixXd(2, 1) << 1.0, 0.0).finished(), {2.5, 2.5});
  }
  SECTION("the 76-storey building has no weight") {
    const Json env = building_env({{"path", "builtin:seventy_six_storey"}}, kPaperLikeTest, 5);
    ControlledEnv built = build_controlled_env(env, zero_prior(), building_origin());
    const EpisodeResult result = run_episode(*built.env, 0, zero_action());
    const Json metrics = result.response.to_json();
    CHECK(metrics["criteria"]["peak_force_over_weight"]["value"].is_null());
    CHECK(metrics["criteria"]["peak_base_shear"]["value"].get<double>() > 0);
    CHECK(result.episode_info["structure"]["weight"].is_null());
  }
}
