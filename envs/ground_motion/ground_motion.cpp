#include "envs/ground_motion/ground_motion.h"

#include "envs/ground_motion/record_io.h"

namespace guidedrl {

namespace {

// One fixed record for every episode.
class FixedRecordSource : public GroundMotionSource {
 public:
  FixedRecordSource(std::shared_ptr<const GroundMotionRecord> record, Interpolation interpolation)
      : record_(std::move(record)), interpolation_(interpolation) {}
  std::shared_ptr<const GroundMotionRecord> draw(uint64_t) override { return record_; }
  Interpolation interpolation() const override { return interpolation_; }

 private:
  std::shared_ptr<const GroundMotionRecord> record_;
  Interpolation interpolation_;
};

Interpolation read_interpolation(ConfigReader& block) {
  return block.string("interpolation", "linear", {"linear", "hold"}) == "hold"
             ? Interpolation::kHold
             : Interpolation::kLinear;
}

}  // namespace

std::unique_ptr<GroundMotionSource> make_ground_motion(ConfigReader& block) {
  block.string("type", "record", {"record"});
  const Interpolation interpolation = read_interpolation(block);
  const std::string path = block.path_value("path");
  std::optional<double> dt;
  if (block.has("dt")) dt = block.number("dt", std::nullopt, Range::positive());
  auto record = std::make_shared<GroundMotionRecord>(read_csv_record(path, dt));
  block.done();
  return std::make_unique<FixedRecordSource>(std::move(record), interpolation);
}

}  // namespace guidedrl
