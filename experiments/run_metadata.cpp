#include "experiments/run_metadata.h"

#include <fmt/format.h>
#include <spdlog/version.h>
#include <torch/version.h>

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "guidedrl_git_revision.h"  // generated at build time

namespace guidedrl {

#ifndef GUIDEDRL_VERSION
#define GUIDEDRL_VERSION "0.0.0"
#endif

void accept_run_sections(ConfigReader& top) {
  for (const char* section : {"seed", "env", "prior", "agent", "train", "eval", "test", "sweep",
                              "safety", "name", "description"}) {
    top.accept(section);
  }
}

std::string first_difference(const Json& there, const Json& here) {
  const Json patch = Json::diff(there, here);
  if (patch.empty()) return "no difference";
  Json::json_pointer pointer(patch[0]["path"].get<std::string>());
  // An item added to or removed from a list ("/-" or an index): show the whole list.
  const bool in_list = !pointer.empty() && there.contains(pointer.parent_pointer()) &&
                       there.at(pointer.parent_pointer()).is_array();
  if (in_list) pointer = pointer.parent_pointer();
  const auto shown = [&](const Json& doc) {
    return doc.contains(pointer) ? doc.at(pointer).dump() : std::string("absent");
  };
  std::string path = pointer.to_string().substr(1);
  std::replace(path.begin(), path.end(), '/', '.');
  return fmt::format("{} = {} there, {} here", path.empty() ? "(top level)" : path, shown(there),
                     shown(here));
}

Json resolved_config(const ConfigDocument& doc) {
  Json resolved = doc.root;
  resolved["guidedrl"] = {
      {"version", GUIDEDRL_VERSION},
      {"git_revision", GUIDEDRL_GIT_REVISION},
      {"config_file", doc.origin->file},
      {"config_directory", std::filesystem::absolute(doc.origin->directory).lexically_normal()},
      {"libraries",
       {{"libtorch", TORCH_VERSION},
        {"eigen",
         fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
        {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR,
                                      NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)},
        {"spdlog", fmt::format("{}.{}.{}", SPDLOG_VER_MAJOR, SPDLOG_VER_MINOR, SPDLOG_VER_PATCH)},
        {"fmt", FMT_VERSION}}}};
  return resolved;
}

ConfigDocument load_run_config(const std::string& run_directory) {
  const std::string file = run_directory + "/config.json";
  if (!std::filesystem::exists(file)) {
    throw InputError(run_directory + ": not a run directory (no config.json)");
  }
  return load_config(file);
}

}  // namespace guidedrl
