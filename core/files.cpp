#include "core/files.h"

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace guidedrl {

namespace fs = std::filesystem;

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

namespace {

// The hidden file that marks a directory as the output of a command (its one line).
constexpr const char* kOwnerMark = ".guidedrl-output";

}  // namespace

void mark_output_of(const std::string& directory, const std::string& command) {
  write_file_atomic(directory + "/" + kOwnerMark, command + "\n");
}

StagedDirectory::StagedDirectory(std::string final_path, std::optional<Owner> owner)
    : final_(std::move(final_path)), owner_(std::move(owner)) {
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  check_replaceable();
  const fs::path target(final_);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code error;
  fs::create_directories(parent, error);
  if (error) throw InputError(final_ + ": cannot create parent directory: " + error.message());
  staging_ =
      (parent / ("." + target.filename().string() + ".partial." + std::to_string(::getpid())))
          .string();
  fs::remove_all(staging_, error);
  fs::create_directory(staging_, error);
  if (error) throw InputError(final_ + ": cannot create output directory: " + error.message());
  if (owner_) mark_output_of(staging_, owner_->command);
}

void StagedDirectory::check_replaceable() const {
  if (!owner_) return;
  std::error_code error;
  const fs::file_status status = fs::status(final_, error);
  if (!fs::exists(status)) return;
  const std::string where = owner_->flag + " " + final_;
  if (!fs::is_directory(status)) throw InputError(where + ": exists and is not a directory");
  const fs::path inside = fs::current_path().lexically_relative(fs::canonical(final_));
  if (!inside.empty() && *inside.begin() != "..") {
    throw InputError(where + ": is the current directory or above it; give a new directory");
  }
  if (fs::is_empty(final_)) return;
  std::ifstream mark(final_ + "/" + kOwnerMark);
  std::string command;
  std::getline(mark, command);
  if (command != owner_->command) {
    throw InputError(fmt::format(
        "{}: the directory exists and is not the output of an earlier `guidedrl {}`, which is "
        "all it would replace; remove it or give a new directory",
        where, owner_->command));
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
  fs::remove_all(final_, error);
  fs::rename(staging_, final_, error);
  if (error) throw InputError(final_ + ": cannot move output into place: " + error.message());
  committed_ = true;
}

}  // namespace guidedrl
