#pragma once

#include <functional>
#include <string>

#include "core/config.h"

namespace guidedrl {

// Writes `content` to a temporary file beside `path`, then renames it over `path`, so that a
// reader never sees a half-written file.
void write_file_atomic(const std::string& path, const std::string& content);
void write_json_atomic(const std::string& path, const Json& value);
// The same for any writer: `write` fills the temporary path it is given, which then replaces
// `path`.
void write_atomic(const std::string& path, const std::function<void(const std::string&)>& write);

// Creates a fresh staging directory for `final_path` (same parent, hidden name) and, on commit(),
// renames it to `final_path`. Destroyed uncommitted, it removes itself: a failed command leaves
// no half-written output directory behind.
class StagedDirectory {
 public:
  explicit StagedDirectory(std::string final_path);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::string& path() const { return staging_; }
  // Replaces an existing `final_path`.
  void commit();

 private:
  std::string final_;
  std::string staging_;
  bool committed_ = false;
};

}  // namespace guidedrl
