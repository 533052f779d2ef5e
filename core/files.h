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

// Refuses (InputError naming `flag`) an output path that guidedrl could never own: "", ".", "..",
// "/", the home directory, the current directory or any directory above it, and a path that
// exists and is not a directory.
void check_output_path(const std::string& path, const std::string& flag);

// Marks `directory` as an output of `command` ("run", "simulate", ...), which guidedrl may then
// replace or resume (a sweep marks the directories it prepares for its points).
void mark_output_of(const std::string& directory, const std::string& command);
// The command `directory` is marked as an output of, or "" when it carries no mark.
std::string output_mark(const std::string& directory);
// Whether `directory` holds nothing, or nothing but guidedrl's lock file.
bool is_empty_directory(const std::string& directory);

// Removes the staging directories StagedDirectory makes for `final_path` (".NAME.partial.*"
// beside it), whatever process made them: a killed command leaves its own behind.
void remove_staging_leftovers(const std::string& final_path);

// One writer per directory: an advisory lock (flock) on DIRECTORY/.guidedrl-lock, which records
// the holder's PID, held for the object's life and released by the kernel if the process dies.
// A directory another process holds is an InputError naming `flag` and that PID.
class DirectoryLock {
 public:
  DirectoryLock(const std::string& directory, const std::string& flag);
  ~DirectoryLock();
  // Refuses, as the constructor does, a directory another process holds, without creating or
  // changing anything in it (for the checks made before a command knows the directory is its).
  static void check_not_held(const std::string& directory, const std::string& flag);
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int descriptor_ = -1;
};

// Creates a fresh staging directory for `final_path` (same parent, hidden name) and, on commit(),
// puts it in place of `final_path` in one atomic exchange. Destroyed uncommitted, it removes
// itself: a failed command leaves no half-written output directory behind.
//
// With an `owner` (a command writing to a directory the user named), it refuses — InputError
// naming the flag, before any work is done — what check_output_path refuses, and a non-empty
// directory that is not an earlier output of the same command: a command replaces only what it
// wrote itself.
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
