#pragma once

#include <optional>
#include <string>

#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

// Reads a CSV record: either a `time_s,ground_accel_m_s2` header with a uniform time column, or a
// single column of accelerations [m/s^2] with the sample period `dt`. InputError on a missing or
// empty file, a non-numeric cell (with its line number) or a non-uniform time column.
GroundMotionRecord read_csv_record(const std::string& path, std::optional<double> dt);

}  // namespace guidedrl
