#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>

namespace guidedrl {

// A checkpoint is one archive with a nested archive per part (module, optimiser, scalar, ...);
// any type with save(OutputArchive&) const / load(InputArchive&) is a part.
template <class Part>
void write_part(torch::serialize::OutputArchive& archive, const std::string& key,
                const Part& part) {
  torch::serialize::OutputArchive child;
  part.save(child);
  archive.write(key, child);
}

template <class Part>
void read_part(torch::serialize::InputArchive& archive, const std::string& key, Part& part) {
  torch::serialize::InputArchive child;
  archive.read(key, child);
  part.load(child);
}

// A named part of an agent's checkpoint, whatever its type; it refers to `part`, which must
// outlive it (an agent's member).
struct CheckpointPart {
  std::function<void(torch::serialize::OutputArchive&)> write;
  std::function<void(torch::serialize::InputArchive&)> read;

  template <class Part>
  static CheckpointPart of(const std::string& key, Part& part) {
    return {[&part, key](torch::serialize::OutputArchive& a) { write_part(a, key, part); },
            [&part, key](torch::serialize::InputArchive& a) { read_part(a, key, part); }};
  }
};

// A count an agent keeps across checkpoints (updates done, for a delayed step).
struct CheckpointCounter {
  int64_t value = 0;

  void save(torch::serialize::OutputArchive& archive) const {
    archive.write("value", torch::tensor({value}));
  }
  void load(torch::serialize::InputArchive& archive) {
    torch::Tensor saved;
    archive.read("value", saved);
    value = saved[0].item<int64_t>();
  }
};

}  // namespace guidedrl
