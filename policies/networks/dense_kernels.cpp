#include "policies/networks/dense_kernels.h"

#include <cblas.h>

#include <algorithm>
#include <cmath>

namespace guidedrl::dense {

void matmul_transposed_weight(const float* x, int64_t rows, int64_t in, const float* w, int64_t out,
                              float* y) {
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, rows, out, in, 1.0f, x, in, w, in, 0.0f, y,
              out);
}

// The loops below are written to vectorise (restrict pointers, selects instead of branches):
// a branch on the sign of 65 536 activations mispredicts half the time.

void add_bias_activate(float* y, int64_t rows, int64_t out, const float* b, bool activate,
                       Activation activation) {
  const float slope = static_cast<float>(kLeakyReluSlope);
  const float* __restrict bias = b;
  for (int64_t i = 0; i < rows; ++i) {
    float* __restrict row = y + i * out;
    if (!activate) {
      for (int64_t j = 0; j < out; ++j) row[j] += bias[j];
      continue;
    }
    switch (activation) {
      case Activation::kLeakyRelu:
        for (int64_t j = 0; j < out; ++j) {
          // max(z, 0) + slope min(z, 0) is z > 0 ? z : slope z exactly, without a branch.
          const float z = row[j] + bias[j];
          row[j] = std::max(z, 0.0f) + slope * std::min(z, 0.0f);
        }
        break;
      case Activation::kRelu:
        for (int64_t j = 0; j < out; ++j) {
          const float z = row[j] + bias[j];
          row[j] = z > 0.0f ? z : 0.0f;
        }
        break;
      case Activation::kTanh:
        for (int64_t j = 0; j < out; ++j) row[j] = std::tanh(row[j] + bias[j]);
        break;
    }
  }
}

void activation_backward(float* g, const float* y, int64_t rows, int64_t out, bool activate,
                         Activation activation, float* db) {
  const float slope = static_cast<float>(kLeakyReluSlope);
  for (int64_t i = 0; i < rows; ++i) {
    float* __restrict grad = g + i * out;
    const float* __restrict value = y + i * out;
    if (activate) {
      // The derivative from the output: leaky ReLU keeps the sign, as torch's in-place backward.
      switch (activation) {
        case Activation::kLeakyRelu:
          for (int64_t j = 0; j < out; ++j) grad[j] *= value[j] > 0.0f ? 1.0f : slope;
          break;
        case Activation::kRelu:
          for (int64_t j = 0; j < out; ++j) grad[j] = value[j] > 0.0f ? grad[j] : 0.0f;
          break;
        case Activation::kTanh:
          for (int64_t j = 0; j < out; ++j) grad[j] *= 1.0f - value[j] * value[j];
          break;
      }
    }
    if (db != nullptr) {
      float* __restrict bias = db;
      for (int64_t j = 0; j < out; ++j) bias[j] += grad[j];
    }
  }
}

void accumulate_weight_gradient(const float* g, int64_t rows, int64_t out, const float* x,
                                int64_t in, float* dw) {
  cblas_sgemm(CblasRowMajor, CblasTrans, CblasNoTrans, out, in, rows, 1.0f, g, out, x, in, 1.0f, dw,
              in);
}

void input_gradient(const float* g, int64_t rows, int64_t out, const float* w, int64_t in,
                    int64_t first, int64_t count, float* dx) {
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, count, out, 1.0f, g, out, w + first,
              in, 0.0f, dx, count);
}

}  // namespace guidedrl::dense
