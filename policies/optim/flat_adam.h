#pragma once

#include <torch/torch.h>

#include "policies/fused/flat_parameters.h"

namespace guidedrl {

// Adam (Kingma & Ba, with torch.optim.Adam's defaults and arithmetic: β = (0.9, 0.999), ε = 1e-8,
// bias-corrected, no weight decay) over a module's flat parameter buffer: one vectorised loop over
// all parameters per step instead of five tensor operations per parameter tensor.
class FlatAdam {
 public:
  FlatAdam(torch::nn::Module& module, double learning_rate);

  void step();
  // step(), and in the same pass over the buffers the Polyak average of a target network with the
  // stepped parameters, target ← target + tau (p - target), rounded as torch's lerp_ rounds it.
  void step_and_average(FlatParameters& target, double tau);
  void set_learning_rate(double learning_rate) { learning_rate_ = learning_rate; }
  FlatParameters& parameters() { return parameters_; }

  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  void run_step(float* target, double tau);

  FlatParameters parameters_;
  torch::Tensor exp_avg_, exp_avg_sq_;
  int64_t steps_ = 0;
  double learning_rate_;
};

}  // namespace guidedrl
