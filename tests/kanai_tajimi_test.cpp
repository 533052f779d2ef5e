#include "envs/ground_motion/kanai_tajimi.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.h"
#include "envs/ground_motion/welch_psd.h"

using namespace guidedrl;
using Catch::Matchers::Contains;

namespace {

const auto kOrigin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", ""});

KanaiTajimiOptions tajimi(double dt) {
  KanaiTajimiOptions o;  // omega_g = 15.6, zeta_g = 0.6
  o.s0 = 0.01;
  o.dt = dt;
  o.duration = 20.0;
  return o;
}

std::vector<std::shared_ptr<const GroundMotionRecord>> realisations(
    const KanaiTajimiGenerator& generator, int count) {
  std::vector<std::shared_ptr<const GroundMotionRecord>> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(std::make_shared<const GroundMotionRecord>(generator.generate(1000 + i)));
  }
  return out;
}

double mean_square(const std::vector<std::shared_ptr<const GroundMotionRecord>>& records) {
  double sum = 0.0;
  size_t count = 0;
  for (const auto& r : records) {
    for (double a : r->accel) sum += a * a;
    count += r->accel.size();
  }
  return sum / count;
}

KanaiTajimiOptions options_of(const std::string& text) {
  Json block = Json::parse(text);
  ConfigReader reader(&block, "gm", kOrigin);
  return KanaiTajimiOptions::from_config(reader);
}

}  // namespace

TEST_CASE("the Van Loan discretisation is exact at any dt: P = Phi P Phi' + Qd") {
  const double closed_form = M_PI * 0.01 * 15.6 * (1 + 4 * 0.36) / (2 * 0.6);
  REQUIRE(closed_form == Approx(0.9965).margin(1e-4));
  for (double dt : {0.001, 0.02, 0.5}) {
    KanaiTajimiOptions o = tajimi(dt);
    for (bool clough_penzien : {false, true}) {
      if (clough_penzien) o.omega_f = 1.56;
      const KanaiTajimiGenerator g(o);
      const Eigen::MatrixXd& p = g.stationary_covariance();
      const Eigen::MatrixXd residual =
          g.transition() * p * g.transition().transpose() + g.noise_covariance() - p;
      CHECK(residual.norm() < 1e-9 * p.norm());
      if (!clough_penzien) CHECK(g.stationary_variance() == Approx(closed_form).epsilon(1e-10));
    }
  }
  // Free decay of the filter: Phi = exp(A dt) has the damped-oscillator eigenvalues.
  const KanaiTajimiGenerator g(tajimi(0.02));
  const std::complex<double> pole(-0.6 * 15.6, 15.6 * std::sqrt(1 - 0.36));
  const auto eigenvalues = g.transition().eigenvalues();
  CHECK(std::abs(eigenvalues[0]) == Approx(std::abs(std::exp(pole * 0.02))).epsilon(1e-12));
}

TEST_CASE("stationary realisations match the analytical variance and PSD") {
  // omega_g = 15.6, zeta_g = 0.6, S0 = 0.01, dt = 0.01: 200 realisations of 20 s.
  const KanaiTajimiGenerator g(tajimi(0.01));
  const auto records = realisations(g, 200);
  REQUIRE(records.front()->accel.size() == 2001);
  const double variance = mean_square(records);
  CHECK(std::abs(variance / 0.99651 - 1.0) < 0.03);
  CHECK(g.expected_mean_square() == Approx(g.stationary_variance()));

  const PowerSpectrum psd = welch_psd(records, 256);
  double worst = 0.0;
  int bins = 0;
  for (size_t k = 0; k < psd.omega.size(); ++k) {
    if (psd.omega[k] < 2.0 || psd.omega[k] > 40.0) continue;
    worst = std::max(worst, std::abs(psd.density[k] / g.psd(psd.omega[k]) - 1.0));
    ++bins;
  }
  CHECK(bins == 16);
  CHECK(worst < 0.10);
  INFO("sample variance " << variance << ", worst PSD error " << worst);
  CHECK(g.psd(0.0) == Approx(0.01));
  CHECK(g.psd(15.6) == Approx(0.01 * (1 + 4 * 0.36) / (4 * 0.36)));
}

TEST_CASE("a seed gives the same samples bit for bit, another seed others") {
  const KanaiTajimiGenerator g(tajimi(0.02));
  const GroundMotionRecord a = g.generate(42), b = g.generate(42), c = g.generate(43);
  CHECK(a.accel == b.accel);
  CHECK(a.accel != c.accel);
  CHECK(a.name == "kanai_tajimi:42");
  CHECK(a.seed == 42);
  CHECK(a.accel.size() == 1001);
  // A second generator with the same options is the same function of the seed.
  CHECK(KanaiTajimiGenerator(tajimi(0.02)).generate(42).accel == a.accel);
}

TEST_CASE("envelopes shape the realisations and pga fixes their peak") {
  Envelope trapezoid{Envelope::Type::kTrapezoid, 2.0, 6.0, 0.5};
  CHECK(trapezoid.at(1.0) == Approx(0.25));
  CHECK(trapezoid.at(4.0) == 1.0);
  CHECK(trapezoid.at(8.0) == Approx(std::exp(-1.0)));
  Envelope shinozuka;
  shinozuka.type = Envelope::Type::kShinozukaSato;
  shinozuka.a = 0.2, shinozuka.b = 1.0;
  const double t_peak = std::log(5.0) / 0.8;
  CHECK(shinozuka.at(0.0) == 0.0);
  CHECK(shinozuka.at(t_peak) == Approx(1.0));
  CHECK(shinozuka.at(t_peak + 0.1) < 1.0);
  CHECK(shinozuka.at(t_peak - 0.1) < 1.0);

  KanaiTajimiOptions o = tajimi(0.01);
  o.envelope = trapezoid;
  const KanaiTajimiGenerator modulated(o);
  const auto records = realisations(modulated, 200);
  // E[a(t)^2] = e(t)^2 sigma^2, pooled over the samples.
  CHECK(mean_square(records) == Approx(*modulated.expected_mean_square()).epsilon(0.03));
  CHECK(*modulated.expected_mean_square() < 0.6 * modulated.stationary_variance());
  CHECK(records[0]->accel[0] == 0.0);

  o.pga = 5.5;
  const KanaiTajimiGenerator scaled(o);
  CHECK(scaled.generate(3).pga() == Approx(5.5).epsilon(1e-14));
  CHECK(!scaled.expected_mean_square());
}

TEST_CASE("the Clough-Penzien high-pass removes the power at omega = 0") {
  KanaiTajimiOptions o = tajimi(0.01);
  o.omega_f = 1.56;
  o.zeta_f = 0.6;
  const KanaiTajimiGenerator g(o);
  CHECK(g.psd(0.0) == 0.0);
  CHECK(g.psd(0.3) < 0.01 * 0.01);
  CHECK(g.psd(15.6) == Approx(KanaiTajimiGenerator(tajimi(0.01)).psd(15.6)).epsilon(0.01));
  // The variance from the Lyapunov equation is the integral of the PSD: midpoint rule up to W,
  // and the tail of S ~ s0 4 zeta_g^2 omega_g^2 / omega^2 beyond it.
  const double top = 5000.0, step = 0.001;
  double integral = 2.0 * 0.01 * 4 * 0.36 * 15.6 * 15.6 / top;
  for (double w = step / 2; w < top; w += step) integral += 2.0 * g.psd(w) * step;
  CHECK(g.stationary_variance() == Approx(integral).epsilon(1e-5));
  CHECK(mean_square(realisations(g, 200)) == Approx(g.stationary_variance()).epsilon(0.03));
}

TEST_CASE("generator blocks are read with defaults and rejected with the value and the range") {
  const KanaiTajimiOptions o = options_of(
      R"({"s0": 0.02, "omega_f": 1.5, "envelope": {"type": "trapezoid", "t1": 1, "t2": 5,
          "decay": 0.3}})");
  CHECK(o.omega_g == 15.6);
  CHECK(o.zeta_g == 0.6);
  CHECK(o.zeta_f == 0.6);
  CHECK(*o.omega_f == 1.5);
  CHECK(o.s0 == 0.02);
  CHECK(o.dt == 0.01);
  CHECK(o.envelope.type == Envelope::Type::kTrapezoid);
  CHECK(o.envelope.t2 == 5.0);

  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "zeta_g": 0})"),
                    "test.json: gm.zeta_g = 0: expected a number > 0");
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "zeta_g": -0.2})"),
                    "test.json: gm.zeta_g = -0.2: expected a number > 0");
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "dt": 0})"),
                    "test.json: gm.dt = 0: expected a number > 0");
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "dt": -0.01})"),
                    "test.json: gm.dt = -0.01: expected a number > 0");
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "pga": 3})"), Contains("not both"));
  CHECK_THROWS_WITH(options_of(R"({"omega_g": 10})"),
                    Contains("gm.s0: missing; set s0 (white-noise intensity"));
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "zeta_f": 0.5})"), Contains("needs omega_f"));
  CHECK_THROWS_WITH(
      options_of(
          R"({"s0": 0.01, "envelope": {"type": "trapezoid", "t1": 4, "t2": 2, "decay": 1}})"),
      Contains("gm.envelope.t2 = 2: expected t2 >= t1 = 4"));
  CHECK_THROWS_WITH(
      options_of(R"({"s0": 0.01, "envelope": {"type": "shinozuka_sato", "a": 1, "b": 0.5}})"),
      Contains("gm.envelope.b = 0.5: expected b > a = 1"));
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "envelope": {"type": "box"}})"),
                    Contains("expected one of none, trapezoid, shinozuka_sato"));
  CHECK_THROWS_WITH(options_of(R"({"s0": 0.01, "dt": 1e-9, "duration": 1000})"),
                    Contains("more than"));
}
