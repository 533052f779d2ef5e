// guidedrl ground-motion CONFIG --out DIR [--count N]: the records an env would draw from one
// ground-motion block (the schema of env.ground_motion), as CSV, with summary.json: per record its
// PGA, RMS and seed; pooled over all, the sample variance and the averaged Welch PSD, next to the
// analytical ones when the block is a generator.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "core/files.h"
#include "core/registry.h"
#include "envs/ground_motion/ground_motion.h"
#include "envs/ground_motion/kanai_tajimi.h"
#include "envs/ground_motion/welch_psd.h"
#include "experiments/cli/command.h"

namespace guidedrl {

namespace {

using Records = std::vector<std::shared_ptr<const GroundMotionRecord>>;

// Welch segment: at dt = 0.01 s a resolution of 2.5 rad/s, and over 200 records of 20 s a
// scatter of about 2 % per frequency.
constexpr int kMaxSegment = 256;
constexpr int kAliases = 2000;  // images of S summed each side; the tail left is < 1e-3 of S

std::string record_csv(const GroundMotionRecord& record) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "time_s,ground_accel_m_s2\n");
  for (size_t i = 0; i < record.accel.size(); ++i) {
    fmt::format_to(std::back_inserter(out), "{:.10g},{}\n", i * record.dt, record.accel[i]);
  }
  return fmt::to_string(out);
}

double pooled_variance(const Records& records) {
  double sum = 0.0, sum_squares = 0.0;
  size_t count = 0;
  for (const auto& record : records) {
    for (double a : record->accel) sum += a, sum_squares += a * a;
    count += record->accel.size();
  }
  const double mean = sum / count;
  return sum_squares / count - mean * mean;
}

// The averaged Welch PSD (and the generator's analytical one), or null when the records do not
// share a sample period.
Json spectrum(const Records& records, const KanaiTajimiGenerator* generator) {
  size_t shortest = records.front()->accel.size();
  for (const auto& record : records) {
    if (record->dt != records.front()->dt) return nullptr;
    shortest = std::min(shortest, record->accel.size());
  }
  int segment = 2;
  while (segment * 2 <= kMaxSegment && static_cast<size_t>(segment) * 2 <= shortest) segment *= 2;
  const PowerSpectrum psd = welch_psd(records, segment);
  Json out = {{"segment_samples", segment}, {"omega", psd.omega}, {"estimate", psd.density}};
  if (generator) {
    // The samples' own PSD is S folded into (-pi/dt, pi/dt): aliasing lifts it above S near the
    // Nyquist frequency.
    const double sampling = 2.0 * M_PI / records.front()->dt;
    std::vector<double> analytical, aliased;
    for (double omega : psd.omega) {
      analytical.push_back(generator->psd(omega));
      double folded = 0.0;
      for (int k = -kAliases; k <= kAliases; ++k) folded += generator->psd(omega + k * sampling);
      aliased.push_back(folded);
    }
    out["analytical"] = analytical;
    out["analytical_aliased"] = aliased;
  }
  return out;
}

int ground_motion(const std::string& config_file, const std::string& out, int count,
                  const CommonOptions& common) {
  ConfigDocument doc = load_with_overrides(config_file, common);
  ConfigReader block = doc.top();
  const std::unique_ptr<GroundMotionSource> source = make_ground_motion(block);

  Records records;
  for (int i = 0; i < count; ++i) records.push_back(source->draw(static_cast<uint64_t>(i)));
  const KanaiTajimiGenerator* generator = source->generator();
  const double variance = pooled_variance(records);

  StagedDirectory staged(out, StagedDirectory::Owner{"ground-motion", "--out"});
  const int digits = std::max(3, static_cast<int>(std::to_string(count - 1).size()));
  Json realisations = Json::array();
  double mean_pga = 0.0;
  for (int i = 0; i < count; ++i) {
    const GroundMotionRecord& r = *records[i];
    const std::string file = fmt::format("realisation_{:0{}}.csv", i, digits);
    write_file_atomic(staged.path() + "/" + file, record_csv(r));
    realisations.push_back({{"file", file},
                            {"name", r.name},
                            {"seed", r.seed},
                            {"dt", r.dt},
                            {"samples", r.accel.size()},
                            {"duration", r.duration()},
                            {"pga", r.pga()},
                            {"rms", r.rms()}});
    mean_pga += r.pga() / count;
  }
  Json summary = {{"config", doc.root},
                  {"count", count},
                  {"sample_variance", variance},
                  {"analytical_variance", nullptr},
                  {"welch_psd", spectrum(records, generator)},
                  {"realisations", realisations}};
  if (const auto expected = generator ? generator->expected_mean_square() : std::nullopt) {
    summary["analytical_variance"] = *expected;
    summary["variance_relative_error"] = variance / *expected - 1.0;
  }
  write_json_atomic(staged.path() + "/summary.json", summary);
  staged.commit();

  std::string versus;
  if (summary.contains("variance_relative_error")) {
    versus =
        fmt::format(" (analytical {:.5g}, {:+.2f}%)", summary["analytical_variance"].get<double>(),
                    100.0 * summary["variance_relative_error"].get<double>());
  }
  std::printf(
      "%s: %d record(s), dt %g s, %zu samples; sample variance %.5g m^2/s^4%s; mean PGA "
      "%.4g m/s^2\n",
      out.c_str(), count, records.front()->dt, records.front()->accel.size(), variance,
      versus.c_str(), mean_pga);
  return 0;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "", "ground-motion",
    "write the records a ground-motion block draws (CSV) with their statistics (summary.json)",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto config = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      auto count = std::make_shared<int>(1);
      app.add_option("config", *config, "one ground-motion block (JSON), as env.ground_motion")
          ->required();
      app.add_option("--out", *out, "output directory (replaced)")->required();
      app.add_option("--count", *count, "number of draws (episodes 0..N-1)")
          ->capture_default_str()
          ->check(integer_in(1, 100000));
      return [config, out, count, &common] { return ground_motion(*config, *out, *count, common); };
    });

}  // namespace guidedrl
