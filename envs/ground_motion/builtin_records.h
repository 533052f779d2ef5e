#pragma once

#include <memory>
#include <string>
#include <vector>

#include "envs/ground_motion/ground_motion.h"

namespace guidedrl {

// Records that need no files, named "builtin:NAME" in a config: seeded Kanai-Tajimi realisations
// that resemble the paper's training and test records (builtin_records.cpp says how).
const std::vector<std::string>& builtin_record_names();

// The record called `name` (without "builtin:"), generated on first use; nullptr if unknown.
std::shared_ptr<const GroundMotionRecord> builtin_record(const std::string& name);

}  // namespace guidedrl
