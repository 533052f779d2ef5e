#include "policies/optim/polyak.h"

#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "policies/networks/mlp.h"

using namespace guidedrl;

namespace {

struct Pair {
  Mlp target{3, MlpOptions{{8}, Activation::kTanh}, 2};
  Mlp source{3, MlpOptions{{8}, Activation::kTanh}, 2};
  std::vector<torch::Tensor> before = clone(target);

  static std::vector<torch::Tensor> clone(Mlp& m) {
    std::vector<torch::Tensor> out;
    for (const auto& p : m->parameters()) out.push_back(p.detach().clone());
    return out;
  }
};

}  // namespace

TEST_CASE("Polyak with tau = 1 copies the source exactly") {
  Pair pair;
  polyak_update(*pair.target, *pair.source, 1.0);
  const auto t = pair.target->parameters(), s = pair.source->parameters();
  for (size_t i = 0; i < t.size(); ++i) CHECK(torch::equal(t[i], s[i]));
}

TEST_CASE("Polyak with tau = 0 leaves the target exactly unchanged") {
  Pair pair;
  polyak_update(*pair.target, *pair.source, 0.0);
  const auto t = pair.target->parameters();
  for (size_t i = 0; i < t.size(); ++i) CHECK(torch::equal(t[i], pair.before[i]));
}

TEST_CASE("Polyak with tau = 0.005 mixes element-wise") {
  Pair pair;
  polyak_update(*pair.target, *pair.source, 0.005);
  const auto t = pair.target->parameters(), s = pair.source->parameters();
  for (size_t i = 0; i < t.size(); ++i) {
    const torch::Tensor expected = 0.995 * pair.before[i] + 0.005 * s[i];
    CHECK(torch::allclose(t[i], expected, 0.0, 1e-7));
    CHECK_FALSE(torch::equal(t[i], pair.before[i]));
  }
}
