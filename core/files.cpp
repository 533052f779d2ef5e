#include "core/files.h"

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

StagedDirectory::StagedDirectory(std::string final_path) : final_(std::move(final_path)) {
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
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
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
  }
}

void StagedDirectory::commit() {
  std::error_code error;
  fs::remove_all(final_, error);
  fs::rename(staging_, final_, error);
  if (error) throw InputError(final_ + ": cannot move output into place: " + error.message());
  committed_ = true;
}

}  // namespace guidedrl
