#pragma once

#include <torch/torch.h>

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

}  // namespace guidedrl
