#pragma once

#include <cstdint>

#include "policies/networks/mlp.h"

// Row-major float kernels of the hand-written network passes (MlpPass): matrix products go to
// BLAS (the OpenBLAS LibTorch itself calls), the element-wise work is one fused loop each, and
// nothing allocates. Weights are torch.nn.Linear's: w[out, in], b[out].
namespace guidedrl::dense {

// y[rows, out] = x[rows, in] · wᵀ (no bias).
void matmul_transposed_weight(const float* x, int64_t rows, int64_t in, const float* w, int64_t out,
                              float* y);
// y += b on every row, then the activation in place (`activate` false: bias only).
void add_bias_activate(float* y, int64_t rows, int64_t out, const float* b, bool activate,
                       Activation activation);
// g ← g ⊙ act′ given the activation's output y, and db += Σ_rows g (unless db is null).
void activation_backward(float* g, const float* y, int64_t rows, int64_t out, bool activate,
                         Activation activation, float* db);
// dw[out, in] += g[rows, out]ᵀ · x[rows, in].
void accumulate_weight_gradient(const float* g, int64_t rows, int64_t out, const float* x,
                                int64_t in, float* dw);
// dx[rows, count] = g[rows, out] · w[:, first : first + count] (w has `in` columns).
void input_gradient(const float* g, int64_t rows, int64_t out, const float* w, int64_t in,
                    int64_t first, int64_t count, float* dx);

}  // namespace guidedrl::dense
