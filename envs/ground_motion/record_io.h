#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

enum class RecordFormat { kCsv, kAt2 };

// The largest record file read: a 256 MiB text file holds some 2e7 samples or more.
constexpr uintmax_t kMaxRecordFileBytes = uintmax_t{256} << 20;

// The format named by a file's extension (.csv, .at2 in any case), or nullopt.
std::optional<RecordFormat> record_format_from_extension(const std::string& path);

// Reads a CSV record: either a `time_s,ground_accel_m_s2` header with a uniform time column, or a
// single column of accelerations [m/s^2] with the sample period `dt`. InputError on a missing or
// empty file, a non-numeric cell (with its line number), a non-uniform time column or a `dt` that
// contradicts the time column, and on more than kMaxRecordSamples samples.
GroundMotionRecord read_csv_record(const std::string& path, std::optional<double> dt);

// Reads a PEER NGA .AT2 accelerogram: 4 header lines (the 3rd names the units, "UNITS OF G"; the
// 4th holds NPTS and DT, as "NPTS= n, DT= x SEC" or in the older "n x NPTS, DT" layout), then the
// values in rows, converted to m/s^2 (g = 9.80665 m/s^2). InputError on unknown units, a malformed
// header, an NPTS above kMaxRecordSamples or a value count that differs from NPTS.
GroundMotionRecord read_at2_record(const std::string& path);

// Every reader refuses a file that is not regular or exceeds kMaxRecordFileBytes.
//
// Reads a record file once per process: later calls with the same arguments share the record.
std::shared_ptr<const GroundMotionRecord> load_record(const std::string& path, RecordFormat format,
                                                      std::optional<double> dt);

}  // namespace guidedrl
