#include "policies/optim/dual_variable.h"

#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "agent_test_support.h"
#include "policies/optim/torch_adam.h"

using namespace guidedrl;
using guidedrl::testing::reread;

TEST_CASE("a positive signal raises log x by the learning rate on Adam's first step") {
  DualVariable x(0.5, 1e-2);
  CHECK(x.value() == Approx(0.5));
  const double loss = x.update(3.0);
  CHECK(loss == Approx(-std::log(0.5) * 3.0));
  // Adam's first step moves by lr · m̂ / (sqrt(v̂) + eps) = lr · sign(g).
  CHECK(x.log_value() == Approx(std::log(0.5) + 1e-2).epsilon(1e-6));
  DualVariable y(0.5, 1e-2);
  y.update(-3.0);
  CHECK(y.log_value() == Approx(std::log(0.5) - 1e-2).epsilon(1e-6));
}

TEST_CASE("a clipped variable stays in [0, max] while its log moves freely") {
  DualVariable lambda(1.0, 0.1, 1.0);
  for (int i = 0; i < 20; ++i) lambda.update(1.0);
  CHECK(lambda.log_value() > 1.0);
  CHECK(lambda.value() == 1.0);
  for (int i = 0; i < 200; ++i) lambda.update(-1.0);
  CHECK(lambda.value() < 1.0);
  CHECK(lambda.value() >= 0.0);
}

TEST_CASE("a saved dual variable continues with the same Adam state") {
  DualVariable a(2.0, 0.05);
  a.update(1.0);
  a.update(-0.5);
  torch::serialize::OutputArchive out;
  a.save(out);
  torch::serialize::InputArchive in = reread(out);
  DualVariable b(7.0, 0.05);
  b.load(in);
  CHECK(b.log_value() == a.log_value());
  a.update(0.25);
  b.update(0.25);
  CHECK(b.log_value() == a.log_value());
}

TEST_CASE("a dual variable steps as torch::optim::Adam on a 0-dim float tensor, bit for bit") {
  DualVariable x(2.0, 1e-2);
  torch::Tensor reference = torch::full({}, std::log(2.0), torch::requires_grad());
  torch::optim::Adam adam({reference}, torch::optim::AdamOptions(1e-2));
  double learning_rate = 1e-2;
  int64_t differing = 0;
  for (int step = 1; step <= 3000; ++step) {
    if (step % 500 == 0) {  // a learning-rate schedule, as the agents' decay
      learning_rate *= 0.7;
      x.set_learning_rate(learning_rate);
      guidedrl::set_learning_rate(adam, learning_rate);
    }
    const double signal = std::sin(0.37 * step) * (1 + step % 7);
    x.update(signal);
    reference.mutable_grad() = torch::full({}, -signal);
    adam.step();
    differing += x.log_value() != reference.item<double>();
  }
  CHECK(differing == 0);
  CHECK(std::abs(x.log_value() - std::log(2.0)) > 1e-3);  // it did move
}

TEST_CASE("a dual variable checkpointed with torch's Adam state (up to fb7450c) resumes exactly") {
  torch::Tensor reference = torch::full({}, std::log(3.0), torch::requires_grad());
  torch::optim::Adam adam({reference}, torch::optim::AdamOptions(0.02));
  const auto step = [&](double signal) {
    reference.mutable_grad() = torch::full({}, -signal);
    adam.step();
  };
  for (int i = 0; i < 5; ++i) step(0.3 * i - 0.5);
  // The old format: the log value, and the optimiser's own archive.
  torch::serialize::OutputArchive out, saved_adam;
  out.write("log_value", reference.detach().clone());
  adam.save(saved_adam);
  out.write("adam", saved_adam);
  torch::serialize::InputArchive in = reread(out);
  DualVariable x(1.0, 0.02);
  x.load(in);
  CHECK(x.log_value() == reference.item<double>());
  for (int i = 0; i < 20; ++i) {
    const double signal = std::cos(0.7 * i);
    x.update(signal);
    step(signal);
    CHECK(x.log_value() == reference.item<double>());
  }
}
