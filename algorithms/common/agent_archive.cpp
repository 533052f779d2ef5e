#include "algorithms/common/agent_archive.h"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.h"
#include "core/files.h"

namespace guidedrl {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCheckpointFile = "agent.pt";

}  // namespace

torch::serialize::OutputArchive AgentArchive::start(const std::string& algorithm,
                                                    const AgentSpec& spec) {
  torch::serialize::OutputArchive archive;
  archive.write("algorithm", c10::IValue(algorithm));
  archive.write("dims", torch::tensor({static_cast<int64_t>(spec.observation_dim),
                                       static_cast<int64_t>(spec.action_dim)}));
  return archive;
}

void AgentArchive::save(torch::serialize::OutputArchive& archive, const std::string& directory) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) {
    throw InputError(directory + ": cannot create checkpoint directory: " + error.message());
  }
  write_atomic((fs::path(directory) / kCheckpointFile).string(),
               [&](const std::string& temporary) { archive.save_to(temporary); });
}

torch::serialize::InputArchive AgentArchive::load(const std::string& directory,
                                                  const std::string& algorithm,
                                                  const AgentSpec& spec) {
  const std::string path = (fs::path(directory) / kCheckpointFile).string();
  if (!fs::exists(path)) {
    throw InputError(directory + ": not an agent checkpoint (" + kCheckpointFile + " not found)");
  }
  torch::serialize::InputArchive archive;
  archive.load_from(path);
  c10::IValue name;
  archive.read("algorithm", name);
  if (name.toStringRef() != algorithm) {
    throw InputError(fmt::format("{}: checkpoint of a \"{}\" agent; this agent is \"{}\"", path,
                                 name.toStringRef(), algorithm));
  }
  torch::Tensor dims;
  archive.read("dims", dims);
  if (dims[0].item<int64_t>() != spec.observation_dim ||
      dims[1].item<int64_t>() != spec.action_dim) {
    throw InputError(fmt::format(
        "{}: checkpoint for observation_dim {} and action_dim {}; this agent has {} and {}", path,
        dims[0].item<int64_t>(), dims[1].item<int64_t>(), spec.observation_dim, spec.action_dim));
  }
  return archive;
}

}  // namespace guidedrl
