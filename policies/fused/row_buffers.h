#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cstdint>
#include <vector>

// Small helpers of the hand-written updates, on row-major float buffers.
namespace guidedrl::rows {

// out[i] = (left[i, :], right[i, :]): the critics' input (s, a) without torch::cat.
inline void join(const float* left, int64_t left_columns, const float* right, int64_t right_columns,
                 int64_t rows, float* out) {
  for (int64_t i = 0; i < rows; ++i) {
    out = std::copy_n(left + i * left_columns, left_columns, out);
    out = std::copy_n(right + i * right_columns, right_columns, out);
  }
}

// A contiguous float tensor's data, checked (replay batches and noise are such tensors).
inline const float* data(const torch::Tensor& tensor) {
  TORCH_CHECK(tensor.is_contiguous() && tensor.scalar_type() == torch::kFloat,
              "expected a contiguous float tensor");
  return tensor.data_ptr<float>();
}

// mean over `count` floats, accumulated in double.
inline double mean(const float* values, int64_t count) {
  double sum = 0.0;
  for (int64_t i = 0; i < count; ++i) sum += values[i];
  return sum / static_cast<double>(count);
}

}  // namespace guidedrl::rows
