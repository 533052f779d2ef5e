#pragma once

#include <cstdint>
#include <vector>

#include "policies/networks/mlp.h"

namespace guidedrl {

// The forward and backward pass of an Mlp over a batch, written out by hand on buffers allocated
// once: the agents' updates run through it instead of autograd, which at these sizes (batch 256,
// 256 wide) spends a quarter of an update on per-operator dispatch and graph bookkeeping. It reads
// the network's parameters (and, for weight gradients, their .grad() buffers) at every call, so
// it follows optimiser steps and checkpoint loads; its arithmetic is MlpImpl::forward's.
class MlpPass {
 public:
  MlpPass(MlpImpl& network, int64_t max_rows);

  // Runs the network on x [rows, input_dim] and returns its output [rows, output_dim]. Keeps x's
  // address and every layer's output for backward(), until the next forward().
  const float* forward(const float* x, int64_t rows);
  // Back-propagates d_output = ∂loss/∂output [rows, output_dim] (used as scratch) through the
  // last forward(). With `weight_gradients`, writes ∂loss/∂(weights, biases) to the parameters'
  // .grad(), replacing what they held (no zero_grad() needed). With d_input, writes ∂loss/∂x for
  // the input columns [first_input, first_input + input_count) to d_input [rows, input_count].
  void backward(float* d_output, bool weight_gradients, float* d_input = nullptr,
                int64_t first_input = 0, int64_t input_count = 0);

  int64_t output_dim() const { return widths_.back(); }

 private:
  bool activated(size_t layer) const;

  MlpImpl& network_;
  int64_t max_rows_;
  std::vector<int64_t> widths_;              // input, then each layer's output
  std::vector<std::vector<float>> outputs_;  // each layer's (activated) output
  std::vector<float> gradient_, next_gradient_;
  const float* input_ = nullptr;
  int64_t rows_ = 0;
};

}  // namespace guidedrl
