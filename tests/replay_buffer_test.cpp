#include "core/replay_buffer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <set>

#include "agent_test_support.h"
#include "core/error.h"

using namespace guidedrl;
using guidedrl::testing::reread;

namespace {

torch::Generator generator(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

// Transition i: observation (i, -i), action i/10, reward -i, cost i, next observation (i+1, 0),
// done when i is odd.
void add_numbered(ReplayBuffer& buffer, int i) {
  const float obs[2] = {static_cast<float>(i), static_cast<float>(-i)};
  const float action[1] = {i / 10.0f};
  const float next[2] = {static_cast<float>(i + 1), 0.0f};
  buffer.add(obs, action, -i, i, next, i % 2 == 1);
}

}  // namespace

TEST_CASE("a sample gathers whole transitions at the drawn rows") {
  ReplayBuffer buffer(100, 2, 1, 8);
  for (int i = 0; i < 20; ++i) add_numbered(buffer, i);
  auto gen = generator(1);
  const ReplayBatch& b = buffer.sample(gen, false);
  for (int k = 0; k < 8; ++k) {
    const float i = b.observation[k][0].item<float>();
    CHECK(b.observation[k][1].item<float>() == -i);
    CHECK(b.action[k][0].item<float>() == Approx(i / 10.0f));
    CHECK(b.reward[k].item<float>() == -i);
    CHECK(b.cost[k].item<float>() == i);
    CHECK(b.next_observation[k][0].item<float>() == i + 1);
    CHECK(b.done[k].item<float>() == (static_cast<int>(i) % 2 == 1 ? 1.0f : 0.0f));
    CHECK(buffer.indices()[k].item<int64_t>() == static_cast<int64_t>(i));
  }
  CHECK(b.reward.sizes() == torch::IntArrayRef({8}));
}

TEST_CASE("a full buffer overwrites its oldest transitions") {
  ReplayBuffer buffer(3, 2, 1, 3);
  for (int i = 0; i < 5; ++i) add_numbered(buffer, i);
  CHECK(buffer.size() == 3);
  auto gen = generator(2);
  const ReplayBatch& b = buffer.sample(gen, false);
  std::set<float> seen;
  for (int k = 0; k < 3; ++k) seen.insert(b.observation[k][0].item<float>());
  CHECK(seen == std::set<float>{2.0f, 3.0f, 4.0f});
}

TEST_CASE("sampling without replacement never repeats a row within a batch") {
  ReplayBuffer buffer(50, 2, 1, 10);
  for (int i = 0; i < 10; ++i) add_numbered(buffer, i);
  auto gen = generator(3);
  for (int round = 0; round < 100; ++round) {
    if (round == 50) {
      for (int i = 10; i < 40; ++i) add_numbered(buffer, i);
    }
    buffer.sample(gen, false);
    const torch::Tensor idx = buffer.indices();
    std::set<int64_t> distinct(idx.data_ptr<int64_t>(), idx.data_ptr<int64_t>() + 10);
    CHECK(distinct.size() == 10);
    CHECK(*distinct.rbegin() < buffer.size());
  }
  ReplayBuffer small(10, 2, 1, 4);
  add_numbered(small, 0);
  CHECK_THROWS_AS(small.sample(gen, false), std::logic_error);
  // With replacement, a single stored transition fills the batch.
  CHECK(small.sample(gen, true).observation.sum().item<float>() == 0.0f);
}

TEST_CASE("sampling is uniform over the stored transitions, with or without replacement") {
  for (bool with_replacement : {true, false}) {
    ReplayBuffer buffer(1000, 2, 1, 5);
    for (int i = 0; i < 10; ++i) add_numbered(buffer, i);
    auto gen = generator(4);
    std::vector<int> counts(10, 0);
    const int rounds = 20000;
    for (int r = 0; r < rounds; ++r) {
      buffer.sample(gen, with_replacement);
      for (int k = 0; k < 5; ++k) ++counts[buffer.indices()[k].item<int64_t>()];
    }
    // Expected 10000 each; the standard deviation is below 100.
    for (int c : counts) CHECK(std::abs(c - 10000) < 400);
  }
}

TEST_CASE("the same seed draws the same batches and a sample allocates nothing") {
  ReplayBuffer a(100, 2, 1, 16), b(100, 2, 1, 16);
  for (int i = 0; i < 60; ++i) add_numbered(a, i), add_numbered(b, i);
  auto ga = generator(9), gb = generator(9), gc = generator(10);
  const void* where = a.sample(ga, true).observation.data_ptr();
  b.sample(gb, true);
  CHECK(torch::equal(a.indices(), b.indices()));
  for (int r = 0; r < 5; ++r) {
    CHECK(a.sample(ga, false).observation.data_ptr() == where);
    b.sample(gb, false);
    CHECK(torch::equal(a.indices(), b.indices()));
  }
  ReplayBuffer c(100, 2, 1, 16);
  for (int i = 0; i < 60; ++i) add_numbered(c, i);
  c.sample(gc, true);
  CHECK_FALSE(torch::equal(a.indices(), c.indices()));
}

TEST_CASE("a saved buffer restores its transitions and continues the same draws") {
  ReplayBuffer a(8, 2, 1, 4);
  for (int i = 0; i < 11; ++i) add_numbered(a, i);  // wrapped around
  auto ga = generator(5);
  a.sample(ga, false);
  torch::serialize::OutputArchive out;
  a.save(out);
  torch::serialize::InputArchive in = reread(out);
  ReplayBuffer b(8, 2, 1, 4);
  b.load(in, "ckpt");
  CHECK(b.size() == 8);
  auto gb = ga.clone();
  for (int r = 0; r < 3; ++r) {
    const torch::Tensor obs_a = a.sample(ga, false).observation.clone();
    CHECK(torch::equal(obs_a, b.sample(gb, false).observation));
  }
  add_numbered(a, 11);
  add_numbered(b, 11);
  CHECK(torch::equal(a.sample(ga, false).observation, b.sample(gb, false).observation));

  torch::serialize::InputArchive in2 = reread(out);
  ReplayBuffer wrong(16, 2, 1, 4);
  CHECK_THROWS_WITH(wrong.load(in2, "ckpt"),
                    Catch::StartsWith("ckpt: replay buffer of capacity 8, observation_dim 2"));
}
