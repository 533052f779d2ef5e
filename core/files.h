#pragma once

#include <functional>
#include <optional>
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

// Marks `directory` as an output of `command`, which a StagedDirectory owned by that command may
// replace (a sweep marks the directories it prepares for its points).
void mark_output_of(const std::string& directory, const std::string& command);

// Creates a fresh staging directory for `final_path` (same parent, hidden name) and, on commit(),
// renames it to `final_path`. Destroyed uncommitted, it removes itself: a failed command leaves
// no half-written output directory behind.
//
// With an `owner` (a command writing to a directory the user named), it refuses — InputError
// naming the flag, before any work is done — a final_path that is a file, the current directory
// or one above it, or a non-empty directory that is not an earlier output of the same command (a
// hidden file marks its outputs): a command replaces only what it wrote itself.
class StagedDirectory {
 public:
  struct Owner {
    std::string command;  // e.g. "simulate"
    std::string flag;     // e.g. "--out"
  };
  explicit StagedDirectory(std::string final_path, std::optional<Owner> owner = std::nullopt);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::string& path() const { return staging_; }
  // Replaces an existing `final_path`.
  void commit();

 private:
  void check_replaceable() const;

  std::string final_;
  std::optional<Owner> owner_;
  std::string staging_;
  bool committed_ = false;
};

}  // namespace guidedrl
