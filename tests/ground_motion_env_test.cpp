// Ground motions as the env sees them: records at a sample period other than the control
// period, free vibration after a record ends, and per-episode draws behind Env::reset.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/env.h"
#include "envs/ground_motion/record_io.h"
#include "test_support.h"

using namespace guidedrl;

namespace {

struct Response {
  double peak = 0.0, rms = 0.0;
};

std::unique_ptr<Env> make_duffing(const Json& env_block) {
  ConfigDocument doc;
  doc.root = {{"env", env_block}, {"prior", {{"type", "zero"}}}};
  doc.origin = std::make_shared<ConfigOrigin>(ConfigOrigin{"test.json", ""});
  ConfigReader prior_block = doc.reader("prior");
  std::shared_ptr<const Prior> prior = make_prior(prior_block, PriorContext{});
  ConfigReader env = doc.reader("env");
  return make_env(env, prior);
}

// Uncontrolled episode: peak and RMS of the named signal over the step ends.
Response run(Env& env, const std::string& signal, uint64_t seed = 0) {
  const auto& names = env.signal_names();
  const size_t column = std::find(names.begin(), names.end(), signal) - names.begin();
  env.reset(seed);
  const float zero = 0.0f;
  Response r;
  for (int k = 0; k < env.max_episode_steps(); ++k) {
    const double value = env.step(&zero).info.signals[column];
    r.peak = std::max(r.peak, std::abs(value));
    r.rms += value * value;
  }
  r.rms = std::sqrt(r.rms / env.max_episode_steps());
  return r;
}

}  // namespace

TEST_CASE("El Centro at dt 0.01 drives the plant at control period 0.02 as a fine integration") {
  GUIDEDRL_REQUIRE_SHARED(shared);
  const std::string path = *shared + "/data/records/RSN6_IMPVALL_ELC180.AT2";
  auto env = make_duffing({{"type", "duffing"},
                           {"dt", 0.02},
                           {"steps", 1500},
                           {"ground_motion", {{"path", path}, {"interpolation", "linear"}}}});
  const Response response = run(*env, "x");

  // Reference: the paper's plant m x'' + c x' + k x + k3 x^3 = -m ag, ag linear between the
  // record's samples, classical RK4 at h = 0.0005 s (20 steps per record sample).
  const GroundMotionRecord record = read_at2_record(path);
  const double m = 1.0, c = 0.4, k = 100.0, k3 = 1.0, h = 0.0005;
  const auto ag = [&](double t) {
    const double s = t / record.dt;
    const size_t i = static_cast<size_t>(s);
    return record.accel[i] + (s - i) * (record.accel[i + 1] - record.accel[i]);
  };
  const auto accel = [&](double t, double x, double v) {
    return (-c * v - k * x - k3 * x * x * x) / m - ag(t);
  };
  double x = 0.0, v = 0.0, peak = 0.0, sum_squares = 0.0;
  for (int step = 1; step <= 1500 * 40; ++step) {
    const double t = (step - 1) * h;
    const double k1x = v, k1v = accel(t, x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(t + 0.5 * h, x + 0.5 * h * k1x, k2x);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(t + 0.5 * h, x + 0.5 * h * k2x, k3x);
    const double k4x = v + h * k3v, k4v = accel(t + h, x + h * k3x, k4x);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (step % 40 == 0) {  // a control-step end
      peak = std::max(peak, std::abs(x));
      sum_squares += x * x;
    }
  }
  const double rms = std::sqrt(sum_squares / 1500);
  INFO("env peak " << response.peak << " rms " << response.rms << "; reference " << peak << " "
                   << rms);
  // The acceptance bound is 0.5 %; hold it to 1e-4, because silently resampling the record to
  // the control period would move both figures by only 0.25 %.
  CHECK(response.peak == Approx(peak).epsilon(1e-4));
  CHECK(response.rms == Approx(rms).epsilon(1e-4));
  CHECK(peak > 0.05);  // El Centro moves this plant by several centimetres
}

TEST_CASE("a record shorter than the episode ends in free vibration, and the episode says so") {
  auto env = make_duffing({{"type", "duffing"},
                           {"steps", 100},
                           {"ground_motion",
                            {{"type", "kanai_tajimi"},
                             {"s0", 0.01},
                             {"dt", 0.02},
                             {"duration", 1.0},
                             {"per_episode", "fixed"}}}});
  env->reset(0);
  const auto& names = env->signal_names();
  const size_t ground = std::find(names.begin(), names.end(), "ground_acc") - names.begin();
  const size_t x = std::find(names.begin(), names.end(), "x") - names.begin();
  const float zero = 0.0f;
  double ground_before = 0.0, ground_after = 0.0, x_after = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const Step& step = env->step(&zero);
    const double t = k * 0.02, g = std::abs(step.info.signals[ground]);
    if (t < 0.999) ground_before += g;
    if (t > 1.001) ground_after += g;
    if (t > 1.5) x_after = std::max(x_after, std::abs(step.info.signals[x]));
  }
  CHECK(ground_before > 0.0);
  CHECK(ground_after == 0.0);
  CHECK(x_after > 0.0);  // the structure still rings
  const Json info = env->episode_info();
  CHECK(info["free_vibration_from_time"] == Approx(1.0));
  CHECK(info["record_duration"] == Approx(1.0));
}

TEST_CASE("the env draws each episode's ground motion: the trainer only resets") {
  const Json list = {
      {"type", "list"},
      {"records", {{{"path", "builtin:paper_like_train"}}, {{"path", "builtin:paper_like_test"}}}}};
  auto env = make_duffing({{"type", "duffing"}, {"steps", 10}, {"ground_motion", list}});
  std::vector<std::string> labels;
  for (uint64_t seed : {5, 6, 7}) {
    env->reset(seed);
    labels.push_back(env->episode_label());
  }
  CHECK(labels ==
        std::vector<std::string>{"paper_like_train", "paper_like_test", "paper_like_train"});

  // Random realisations: a second env reset with the same seeds sees the same ground motions.
  const Json generator = {{"type", "kanai_tajimi"}, {"pga", 3.0}, {"dt", 0.02}, {"duration", 2}};
  auto a = make_duffing({{"type", "duffing"}, {"steps", 50}, {"ground_motion", generator}});
  auto b = make_duffing({{"type", "duffing"}, {"steps", 50}, {"ground_motion", generator}});
  b->reset(99);
  for (uint64_t seed : {1, 2}) {
    const Response ra = run(*a, "x", seed), rb = run(*b, "x", seed);
    CHECK(ra.peak == rb.peak);
    CHECK(a->episode_label() == b->episode_label());
  }
  CHECK(run(*a, "x", 1).peak != run(*a, "x", 2).peak);
}

TEST_CASE("the built-in records give the paper's uncontrolled response to within 5 %") {
  // The paper's figures on its own records (hold, RK4): peak and RMS displacement [m] and
  // absolute acceleration [m/s^2]; train from its released data, test from its table.
  struct Expected {
    const char* record;
    double peak_x, rms_x, peak_acc, rms_acc;
  };
  for (const Expected& e : {Expected{"paper_like_train", 0.03822, 0.01240, 3.825, 1.241},
                            Expected{"paper_like_test", 0.03439, 0.01209, 3.452, 1.210}}) {
    auto env =
        make_duffing({{"type", "duffing"},
                      {"ground_motion",
                       {{"path", std::string("builtin:") + e.record}, {"interpolation", "hold"}}}});
    const Response x = run(*env, "x"), acc = run(*env, "abs_acc");
    INFO(e.record << ": " << x.peak << " " << x.rms << " " << acc.peak << " " << acc.rms);
    CHECK(x.peak == Approx(e.peak_x).epsilon(0.05));
    CHECK(x.rms == Approx(e.rms_x).epsilon(0.05));
    CHECK(acc.peak == Approx(e.peak_acc).epsilon(0.05));
    CHECK(acc.rms == Approx(e.rms_acc).epsilon(0.05));
  }
}
