#include "envs/ground_motion/ground_motion.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "core/seeding.h"
#include "envs/ground_motion/builtin_records.h"
#include "envs/ground_motion/kanai_tajimi.h"
#include "envs/ground_motion/record_adjustments.h"
#include "envs/ground_motion/record_io.h"

namespace guidedrl {

double GroundMotionRecord::pga() const {
  double peak = 0.0;
  for (double a : accel) peak = std::max(peak, std::abs(a));
  return peak;
}

Json record_episode_info(const GroundMotionRecord& record, double episode_duration) {
  Json info = {{"record", record.name},
               {"record_dt", record.dt},
               {"record_duration", record.duration()},
               {"record_pga", record.pga()},
               {"record_seed", record.seed}};
  // A record shorter than the episode is followed by free vibration (zero ground motion).
  if (record.duration() < episode_duration - 1e-9) {
    info["free_vibration_from_time"] = record.duration();
  }
  return info;
}

double GroundMotionRecord::rms() const {
  if (accel.empty()) return 0.0;
  double sum = 0.0;
  for (double a : accel) sum += a * a;
  return std::sqrt(sum / accel.size());
}

namespace {

// Which record (of a list) or realisation (of a generator) an episode gets.
enum class PerEpisode {
  kFixed,   // the same every episode
  kCycle,   // in turn, by the number of previous draws
  kRandom,  // chosen by the episode's reset seed
};

PerEpisode read_per_episode(ConfigReader& block, const std::string& fallback) {
  const std::string mode = block.string("per_episode", fallback, {"fixed", "cycle", "random"});
  return mode == "fixed"   ? PerEpisode::kFixed
         : mode == "cycle" ? PerEpisode::kCycle
                           : PerEpisode::kRandom;
}

Interpolation read_interpolation(ConfigReader& block) {
  return block.string("interpolation", "linear", {"linear", "hold"}) == "hold"
             ? Interpolation::kHold
             : Interpolation::kLinear;
}

// One fixed record for every episode.
class RecordSource : public GroundMotionSource {
 public:
  RecordSource(std::shared_ptr<const GroundMotionRecord> record, Interpolation interpolation)
      : record_(std::move(record)), interpolation_(interpolation) {}
  std::shared_ptr<const GroundMotionRecord> draw(uint64_t) override { return record_; }
  Interpolation interpolation() const override { return interpolation_; }

 private:
  std::shared_ptr<const GroundMotionRecord> record_;
  Interpolation interpolation_;
};

// A Kanai-Tajimi realisation per episode; its seed is derived from the block's seed and the
// episode ("random"), the draw count ("cycle"), or is the block's seed itself ("fixed"), so that
// any realisation can be regenerated from the seed it reports (`seed` with "fixed"). Derived
// seeds keep 53 bits: exact in JSON numbers and in ConfigReader::integer.
class GeneratorSource : public GroundMotionSource {
 public:
  GeneratorSource(const KanaiTajimiOptions& options, PerEpisode mode, Interpolation interpolation)
      : generator_(options), mode_(mode), interpolation_(interpolation) {}

  std::shared_ptr<const GroundMotionRecord> draw(uint64_t seed) override {
    constexpr uint64_t kSeedBits = (uint64_t{1} << 53) - 1;
    const uint64_t base = generator_.options().seed;
    const uint64_t realisation =
        mode_ == PerEpisode::kFixed
            ? base
            : kSeedBits & mix_seed(base ^ (mode_ == PerEpisode::kCycle
                                               ? derive_seed(draws_, "kanai_tajimi.draw")
                                               : derive_seed(seed, "kanai_tajimi.episode")));
    ++draws_;
    if (!last_ || last_->seed != realisation) {
      last_ = std::make_shared<const GroundMotionRecord>(generator_.generate(realisation));
    }
    return last_;
  }
  Interpolation interpolation() const override { return interpolation_; }
  const KanaiTajimiGenerator* generator() const override { return &generator_; }

 private:
  KanaiTajimiGenerator generator_;
  PerEpisode mode_;
  Interpolation interpolation_;
  uint64_t draws_ = 0;
  std::shared_ptr<const GroundMotionRecord> last_;
};

// One of several sources per episode.
class ListSource : public GroundMotionSource {
 public:
  ListSource(std::vector<std::unique_ptr<GroundMotionSource>> entries, PerEpisode mode,
             Interpolation interpolation)
      : entries_(std::move(entries)), mode_(mode), interpolation_(interpolation) {}

  std::shared_ptr<const GroundMotionRecord> draw(uint64_t seed) override {
    const uint64_t n = entries_.size();
    const uint64_t index = mode_ == PerEpisode::kFixed   ? 0
                           : mode_ == PerEpisode::kCycle ? draws_ % n
                                                         : derive_seed(seed, "ground_motion") % n;
    ++draws_;
    return entries_[index]->draw(seed);
  }
  Interpolation interpolation() const override { return interpolation_; }

 private:
  std::vector<std::unique_ptr<GroundMotionSource>> entries_;
  PerEpisode mode_;
  Interpolation interpolation_;
  uint64_t draws_ = 0;
};

// Refuses a record sampled so finely against the control period that every control step would
// integrate more than kMaxSamplesPerControlPeriod pieces.
void check_sample_period(const ConfigReader& block, const std::string& key, double sample_period,
                         std::optional<double> control_period) {
  if (!control_period || *control_period / sample_period <= kMaxSamplesPerControlPeriod) return;
  block.fail(key, fmt::format("sampled every {:g} s: more than {:g} samples per control period "
                              "of {:g} s; resample the record",
                              sample_period, kMaxSamplesPerControlPeriod, *control_period));
}

std::shared_ptr<const GroundMotionRecord> read_builtin(ConfigReader& block,
                                                       const std::string& path) {
  const std::string name = path.substr(8);
  auto record = builtin_record(name);
  if (!record) {
    std::vector<std::string> known;
    for (const auto& n : builtin_record_names()) known.push_back("builtin:" + n);
    block.fail("path", "unknown built-in record; " + expected_one_of(path, known));
  }
  if (block.has("dt")) block.fail("dt", "a built-in record has its own sample period");
  block.accept("dt");
  if (block.string("format", "auto") != "auto") {
    block.fail("format",
               "a built-in record has its own format; remove format (csv and at2 are "
               "for files)");
  }
  return record;
}

std::shared_ptr<const GroundMotionRecord> read_file(ConfigReader& block, const std::string& path) {
  const std::string format_name = block.string("format", "auto", {"auto", "csv", "at2"});
  std::optional<RecordFormat> format = format_name == "csv"   ? RecordFormat::kCsv
                                       : format_name == "at2" ? RecordFormat::kAt2
                                                              : record_format_from_extension(path);
  if (!format) {
    block.fail("path",
               "cannot tell the format from the extension (.csv or .at2); set format to "
               "\"csv\" or \"at2\"");
  }
  if (!std::filesystem::exists(path)) block.fail("path", "file not found: " + excerpt(path));
  const std::string refusal = input_file_refusal(path, kMaxRecordFileBytes);
  if (!refusal.empty()) block.fail("path", refusal);
  std::optional<double> dt;
  if (block.has("dt")) {
    if (*format == RecordFormat::kAt2) {
      block.fail("dt", "an AT2 record takes its sample period from its header; remove dt");
    }
    dt = block.number("dt", std::nullopt, Range::positive());
  }
  block.accept("dt");
  return load_record(path, *format, dt);
}

std::unique_ptr<GroundMotionSource> make_record(ConfigReader& block, Interpolation interpolation,
                                                std::optional<double> control_period) {
  const std::string path = block.path_value("path");
  auto record = path.rfind("builtin:", 0) == 0 ? read_builtin(block, path) : read_file(block, path);
  const RecordAdjustments adjustments = RecordAdjustments::from_config(block);
  if (!adjustments.empty()) {
    record = std::make_shared<const GroundMotionRecord>(adjustments.apply(*record, block));
  }
  const char* period_key = adjustments.time_scale != 1.0 ? "time_scale"
                           : block.has("dt")             ? "dt"
                                                         : "path";
  check_sample_period(block, period_key, record->dt, control_period);
  return std::make_unique<RecordSource>(std::move(record), interpolation);
}

std::unique_ptr<GroundMotionSource> make_generator(ConfigReader& block, Interpolation interpolation,
                                                   std::optional<double> control_period) {
  const PerEpisode mode = read_per_episode(block, "random");
  const KanaiTajimiOptions options = KanaiTajimiOptions::from_config(block);
  check_sample_period(block, "dt", options.dt, control_period);
  return std::make_unique<GeneratorSource>(options, mode, interpolation);
}

std::unique_ptr<GroundMotionSource> make_list(ConfigReader& block, Interpolation interpolation,
                                              std::optional<double> control_period) {
  const PerEpisode mode = read_per_episode(block, "cycle");
  const std::string expected =
      "expected a non-empty list of record or kanai_tajimi blocks, e.g. [{\"path\": \"a.AT2\"}]";
  if (!block.has("records")) block.fail("records", "missing; " + expected);
  Json& records = block.raw("records");
  if (!records.is_array() || records.empty()) block.fail("records", expected);
  const auto origin = std::make_shared<const ConfigOrigin>(block.origin());
  std::vector<std::unique_ptr<GroundMotionSource>> entries;
  for (size_t i = 0; i < records.size(); ++i) {
    ConfigReader entry(&records[i], fmt::format("{}.{}", block.key_path("records"), i), origin);
    if (entry.has("interpolation")) {
      entry.fail("interpolation", "set interpolation on the list, for all its records");
    }
    const std::string type = entry.string("type", "record", {"record", "kanai_tajimi"});
    entries.push_back(type == "record" ? make_record(entry, interpolation, control_period)
                                       : make_generator(entry, interpolation, control_period));
    entry.done();
  }
  return std::make_unique<ListSource>(std::move(entries), mode, interpolation);
}

}  // namespace

std::unique_ptr<GroundMotionSource> make_ground_motion(ConfigReader& block,
                                                       std::optional<double> control_period) {
  const std::string type = block.string("type", "record", {"record", "kanai_tajimi", "list"});
  const Interpolation interpolation = read_interpolation(block);
  std::unique_ptr<GroundMotionSource> source =
      type == "record"         ? make_record(block, interpolation, control_period)
      : type == "kanai_tajimi" ? make_generator(block, interpolation, control_period)
                               : make_list(block, interpolation, control_period);
  block.done();
  return source;
}

}  // namespace guidedrl
