#pragma once

#include <torch/torch.h>

#include <vector>

namespace guidedrl {

// Keeps every parameter of a module, and its gradient, as a view into one contiguous buffer, so
// that optimiser steps, zeroing and target updates are single loops over n floats instead of a
// dozen small tensor operations per layer. Loading a module (torch::nn::Module::load) replaces
// the parameters' storage; bind() notices that and moves them back into the buffer.
class FlatParameters {
 public:
  explicit FlatParameters(torch::nn::Module& module);

  // Re-binds the parameters to the buffer if something replaced their storage; cheap otherwise.
  void bind();
  torch::Tensor& values() { return values_; }        // [n]
  torch::Tensor& gradients() { return gradients_; }  // [n]
  int64_t size() const { return values_.numel(); }

 private:
  bool bound() const;

  std::vector<torch::Tensor> parameters_;
  torch::Tensor values_, gradients_;
};

}  // namespace guidedrl
