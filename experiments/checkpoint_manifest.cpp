#include "experiments/checkpoint_manifest.h"

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/config.h"
#include "core/error.h"
#include "core/files.h"

namespace guidedrl {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = "manifest.json";

// CRC-32 (IEEE 802.3, as zlib and PNG): enough to tell a damaged or torn file from a whole one.
uint32_t crc32_of(const std::string& bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (const char byte : bytes) crc = table[(crc ^ static_cast<uint8_t>(byte)) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string crc_text(const std::string& bytes) { return fmt::format("{:08x}", crc32_of(bytes)); }

}  // namespace

void write_checkpoint_manifest(const std::string& directory) {
  Json files = Json::object();
  for (const auto& entry : fs::recursive_directory_iterator(directory)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().lexically_relative(directory).generic_string();
    if (name == kManifest) continue;
    const std::string bytes = file_bytes(entry.path());
    files[name] = {{"size", bytes.size()}, {"crc32", crc_text(bytes)}};
  }
  write_json_atomic(directory + "/" + kManifest, {{"files", files}});
}

bool verify_checkpoint_manifest(const std::string& directory, const std::string& remedy) {
  const std::string path = directory + "/" + kManifest;
  if (!fs::exists(path)) {
    if (!fs::exists(directory + "/trainer.json")) {
      throw InputError(
          fmt::format("{}: damaged checkpoint: no trainer.json ({})", directory, remedy));
    }
    return false;
  }
  const auto damaged = [&](const std::string& what) {
    return InputError(fmt::format("{}: damaged checkpoint: {} ({})", directory, what, remedy));
  };
  Json files;
  try {
    files = read_json_file(path).at("files");
  } catch (const std::exception&) {
    throw damaged("its manifest.json is unreadable");
  }
  if (!files.is_object() || files.empty()) throw damaged("its manifest.json lists no files");
  for (const auto& [name, expected] : files.items()) {
    const fs::path file = fs::path(directory) / name;
    if (!fs::is_regular_file(file)) throw damaged(name + " is missing");
    const std::string bytes = file_bytes(file);
    if (!expected.is_object() || Json(bytes.size()) != expected.value("size", Json()) ||
        Json(crc_text(bytes)) != expected.value("crc32", Json())) {
      throw damaged(name + " differs from the size and checksum its manifest.json records");
    }
  }
  return true;
}

}  // namespace guidedrl
