#include "core/files.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace guidedrl {

namespace fs = std::filesystem;

namespace {

// The hidden file that marks a directory as the output of a command (its one line).
constexpr const char* kOwnerMark = ".guidedrl-output";
// The lock file of a directory one process writes (its holder's PID).
constexpr const char* kLockFile = ".guidedrl-lock";

fs::path canonical_or_lexical(const fs::path& path) {
  std::error_code error;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(path), error);
  return error ? fs::absolute(path).lexically_normal() : resolved;
}

// `outer` is `inner` or one of the directories above it.
bool contains_path(const fs::path& outer, const fs::path& inner) {
  const fs::path relative = inner.lexically_relative(outer);
  return !relative.empty() && *relative.begin() != "..";
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  write_atomic(path, [&](const std::string& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (does its directory exist?)");
    out << content;
    out.flush();
    if (!out) throw InputError(path + ": write failed");
  });
}

void write_json_atomic(const std::string& path, const Json& value) {
  write_file_atomic(path, value.dump(2) + "\n");
}

void write_atomic(const std::string& path, const std::function<void(const std::string&)>& write) {
  // The pid keeps two processes writing the same path off each other's temporary.
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  write(temporary);
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) throw InputError(path + ": cannot move into place: " + error.message());
}

void check_output_path(const std::string& path, const std::string& flag) {
  if (path.empty()) throw InputError(flag + " \"\": expected a directory");
  const std::string where = flag + " " + path;
  const fs::path target = canonical_or_lexical(path);
  if (contains_path(target, canonical_or_lexical(fs::current_path()))) {
    throw InputError(where + ": is the current directory or above it; give a new directory");
  }
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home != '\0' && target == canonical_or_lexical(home)) {
    throw InputError(where + ": is the home directory; give a new directory");
  }
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw InputError(where + ": exists and is not a directory");
  }
}

void mark_output_of(const std::string& directory, const std::string& command) {
  write_file_atomic(directory + "/" + kOwnerMark, command + "\n");
}

std::string output_mark(const std::string& directory) {
  std::ifstream mark(directory + "/" + kOwnerMark);
  std::string command;
  std::getline(mark, command);
  return command;
}

bool is_empty_directory(const std::string& directory) {
  for (const auto& entry : fs::directory_iterator(directory)) {
    if (entry.path().filename() != kLockFile) return false;
  }
  return true;
}

void remove_staging_leftovers(const std::string& final_path) {
  const fs::path target(final_path);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = "." + target.filename().string() + ".partial.";
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(parent, error)) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0) {
      std::error_code ignored;
      fs::remove_all(entry.path(), ignored);
    }
  }
}

namespace {

std::string in_use_message(int descriptor, const std::string& directory, const std::string& flag) {
  char holder[32] = {0};
  const ssize_t length = ::pread(descriptor, holder, sizeof holder - 1, 0);
  const std::string pid = length > 0 ? std::string(holder, std::strcspn(holder, "\n")) : "";
  return fmt::format(
      "{} {}: in use by {} ({}/{} holds its lock); wait for it to end or stop it", flag, directory,
      pid.empty() ? std::string("another process") : "process " + pid, directory, kLockFile);
}

}  // namespace

void DirectoryLock::check_not_held(const std::string& directory, const std::string& flag) {
  const int descriptor = ::open((directory + "/" + kLockFile).c_str(), O_RDONLY | O_CLOEXEC);
  if (descriptor < 0) return;  // never locked
  const bool held = ::flock(descriptor, LOCK_SH | LOCK_NB) != 0;
  const std::string message = held ? in_use_message(descriptor, directory, flag) : "";
  ::close(descriptor);
  if (held) throw InputError(message);
}

DirectoryLock::DirectoryLock(const std::string& directory, const std::string& flag) {
  const std::string path = directory + "/" + kLockFile;
  // Close-on-exec: a child (a sweep's point) must not hold its parent's lock.
  descriptor_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (descriptor_ < 0) {
    throw InputError(fmt::format("{} {}: cannot create its lock file {}: {}", flag, directory, path,
                                 std::strerror(errno)));
  }
  if (::flock(descriptor_, LOCK_EX | LOCK_NB) != 0) {
    const std::string message = in_use_message(descriptor_, directory, flag);
    ::close(descriptor_);
    throw InputError(message);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(descriptor_, 0) != 0 ||
      ::pwrite(descriptor_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    ::close(descriptor_);
    throw InputError(fmt::format("{} {}: cannot write its lock file {}", flag, directory, path));
  }
}

DirectoryLock::~DirectoryLock() { ::close(descriptor_); }

StagedDirectory::StagedDirectory(std::string final_path, std::optional<Owner> owner)
    : final_(std::move(final_path)), owner_(std::move(owner)) {
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  check_replaceable();
  const fs::path target(final_);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code error;
  fs::create_directories(parent, error);
  if (error) throw InputError(final_ + ": cannot create parent directory: " + error.message());
  remove_staging_leftovers(final_);
  staging_ =
      (parent / ("." + target.filename().string() + ".partial." + std::to_string(::getpid())))
          .string();
  fs::create_directory(staging_, error);
  if (error) throw InputError(final_ + ": cannot create output directory: " + error.message());
  if (owner_) mark_output_of(staging_, owner_->command);
}

void StagedDirectory::check_replaceable() const {
  if (!owner_) return;
  check_output_path(final_, owner_->flag);
  if (!fs::exists(final_) || fs::is_empty(final_)) return;
  if (output_mark(final_) != owner_->command) {
    throw InputError(fmt::format(
        "{} {}: the directory exists and is not the output of an earlier `guidedrl {}`, which is "
        "all it would replace; remove it or give a new directory",
        owner_->flag, final_, owner_->command));
  }
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
  }
}

void StagedDirectory::commit() {
  check_replaceable();  // again: the directory may have appeared while the command ran
  std::error_code error;
  // One atomic exchange: at every moment `final_` is either the old directory or the new one,
  // so a kill during the commit never leaves it missing. The old one then leaves under the
  // staging name (removed next, or by the next start if this process dies first).
  if (fs::exists(final_) &&
      ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(staging_, error);
    committed_ = true;
    return;
  }
  fs::remove_all(final_, error);  // a file system without the exchange: replace in two steps
  fs::rename(staging_, final_, error);
  if (error) throw InputError(final_ + ": cannot move output into place: " + error.message());
  committed_ = true;
}

}  // namespace guidedrl
