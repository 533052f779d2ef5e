#include "envs/ground_motion/kanai_tajimi.h"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/seeding.h"

namespace guidedrl {

namespace {

// Box-Muller on std::mt19937_64: unlike std::normal_distribution, the same on every standard
// library, so records are reproducible across platforms.
class StandardNormal {
 public:
  explicit StandardNormal(uint64_t seed) : engine_(seed) {}

  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = unit_draw(engine_) + 0x1.0p-53;  // (0, 1], exactly
    const double u2 = unit_draw(engine_);
    const PolarNormal z = box_muller(u1, u2);
    spare_ = z.radius * std::sin(z.angle);
    has_spare_ = true;
    return z.radius * std::cos(z.angle);
  }

  void fill(Eigen::VectorXd& z) {
    for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = (*this)();
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Solves A P + P A' + W = 0 for a stable A through its Kronecker form (n <= 4 here).
Eigen::MatrixXd continuous_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& w) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd kron = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index k = 0; k < n; ++k) {
        kron(i + n * j, k + n * j) += a(i, k);  // (I kron A) vec(P) = vec(A P)
        kron(i + n * j, i + n * k) += a(j, k);  // (A kron I) vec(P) = vec(P A')
      }
    }
  }
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(w.data(), n * n);
  const Eigen::VectorXd solution = kron.fullPivLu().solve(rhs);
  Eigen::MatrixXd p = Eigen::Map<const Eigen::MatrixXd>(solution.data(), n, n);
  return 0.5 * (p + p.transpose());
}

// L with L L' = S for a symmetric positive semi-definite S (rounding may leave tiny negative
// eigenvalues, e.g. for the Clough-Penzien states at a small dt, so no Cholesky).
Eigen::MatrixXd psd_factor(const Eigen::MatrixXd& s) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(s);
  const Eigen::VectorXd roots = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return eigen.eigenvectors() * roots.asDiagonal();
}

}  // namespace

KanaiTajimiOptions KanaiTajimiOptions::from_config(ConfigReader& block) {
  KanaiTajimiOptions o;
  o.omega_g = block.number("omega_g", o.omega_g, Range::positive());
  o.zeta_g = block.number("zeta_g", o.zeta_g, Range::positive());
  if (block.has("omega_f")) {
    o.omega_f = block.number("omega_f", std::nullopt, Range::positive());
    o.zeta_f = block.number("zeta_f", o.zeta_g, Range::positive());
  } else {
    if (block.has("zeta_f")) block.fail("zeta_f", "needs omega_f (the Clough-Penzien high-pass)");
    block.accept("omega_f");
    block.accept("zeta_f");
  }

  const bool has_s0 = block.has("s0"), has_pga = block.has("pga");
  if (has_s0 && has_pga) block.fail("pga", "set either s0 or pga for the intensity, not both");
  if (!has_s0 && !has_pga) {
    block.fail("s0",
               "missing; set s0 (white-noise intensity [m^2/s^3], a number > 0) or pga "
               "(the peak ground acceleration of each realisation [m/s^2])");
  }
  if (has_pga) {
    o.pga = block.number("pga", std::nullopt, Range::positive());
    block.accept("s0");
  } else {
    o.s0 = block.number("s0", std::nullopt, Range::positive());
    block.accept("pga");
  }

  o.dt = block.number("dt", o.dt, Range::positive());
  o.duration = block.number("duration", o.duration, Range::positive());
  if (o.duration / o.dt > kMaxRecordSamples) {
    block.fail("duration", fmt::format("{} s at dt = {} s would be more than {:g} samples",
                                       o.duration, o.dt, kMaxRecordSamples));
  }
  if (o.duration < o.dt) block.fail("duration", fmt::format("expected at least dt = {} s", o.dt));
  ConfigReader envelope = block.child("envelope");
  o.envelope = Envelope::from_config(envelope);
  o.seed = static_cast<uint64_t>(block.integer("seed", 0, Range::exact_non_negative()));
  return o;
}

KanaiTajimiGenerator::KanaiTajimiGenerator(const KanaiTajimiOptions& options)
    : options_(options),
      samples_(static_cast<size_t>(std::floor(options.duration / options.dt + 1e-9)) + 1) {
  const double wg = options.omega_g, zg = options.zeta_g;
  const Eigen::Index n = options.omega_f ? 4 : 2;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  output_ = Eigen::VectorXd::Zero(n);
  a(0, 1) = 1.0;
  a(1, 0) = -wg * wg;
  a(1, 1) = -2.0 * zg * wg;
  g(1) = -1.0;
  output_ << -wg * wg, -2.0 * zg * wg;
  if (options.omega_f) {
    const double wf = *options.omega_f, zf = options.zeta_f;
    a(2, 3) = 1.0;
    a.block(3, 0, 1, 2) = output_.head(2).transpose();  // driven by a_KT
    a(3, 2) = -wf * wf;
    a(3, 3) = -2.0 * zf * wf;
    output_ = a.row(3).transpose();  // ag = y''
  }

  // Van Loan: exp([[-A, G q G'], [0, A']] dt) = [[., M12], [0, M22]], Phi = M22', Qd = Phi M12.
  const Eigen::MatrixXd w = (2.0 * M_PI * options.s0) * g * g.transpose();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  m.topLeftCorner(n, n) = -a;
  m.topRightCorner(n, n) = w;
  m.bottomRightCorner(n, n) = a.transpose();
  const Eigen::MatrixXd e = (m * options.dt).exp();
  phi_ = e.bottomRightCorner(n, n).transpose();
  qd_ = phi_ * e.topRightCorner(n, n);
  qd_ = 0.5 * (qd_ + qd_.transpose());
  p_ = continuous_lyapunov(a, w);
  noise_factor_ = psd_factor(qd_);
  stationary_factor_ = psd_factor(p_);
}

GroundMotionRecord KanaiTajimiGenerator::generate(uint64_t seed) const {
  GroundMotionRecord record;
  record.name = fmt::format("kanai_tajimi:{}", seed);
  record.dt = options_.dt;
  record.seed = seed;
  record.accel.resize(samples_);

  StandardNormal normal(seed);
  const Eigen::Index n = phi_.rows();
  Eigen::VectorXd z(n), state(n), next(n);
  normal.fill(z);
  state.noalias() = stationary_factor_ * z;
  for (size_t k = 0; k < samples_; ++k) {
    record.accel[k] = output_.dot(state) * options_.envelope.at(k * options_.dt);
    normal.fill(z);
    next.noalias() = phi_ * state;
    next.noalias() += noise_factor_ * z;
    state.swap(next);
  }
  if (options_.pga) {
    const double scale = *options_.pga / record.pga();
    for (double& value : record.accel) value *= scale;
  }
  return record;
}

double KanaiTajimiGenerator::psd(double omega) const {
  const double wg = options_.omega_g, zg = options_.zeta_g, w2 = omega * omega;
  const double cross = 4.0 * zg * zg * wg * wg * w2;
  double s = options_.s0 * (wg * wg * wg * wg + cross) / ((wg * wg - w2) * (wg * wg - w2) + cross);
  if (options_.omega_f) {
    const double wf = *options_.omega_f, zf = options_.zeta_f;
    s *= w2 * w2 / ((wf * wf - w2) * (wf * wf - w2) + 4.0 * zf * zf * wf * wf * w2);
  }
  return s;
}

double KanaiTajimiGenerator::stationary_variance() const { return output_.dot(p_ * output_); }

std::optional<double> KanaiTajimiGenerator::expected_mean_square() const {
  if (options_.pga) return std::nullopt;
  double sum = 0.0;
  for (size_t k = 0; k < samples_; ++k) {
    const double e = options_.envelope.at(k * options_.dt);
    sum += e * e;
  }
  return stationary_variance() * sum / samples_;
}

}  // namespace guidedrl
