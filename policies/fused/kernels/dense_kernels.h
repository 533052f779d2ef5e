#pragma once

#include <cstdint>

#include "policies/networks/mlp.h"

// Row-major float kernels of the hand-written network passes (MlpPass): matrix products go to
// gemm() below, the element-wise work is one fused loop each, and nothing allocates. Weights are
// torch.nn.Linear's: w[out, in], b[out].
namespace guidedrl::dense {

// The kernel behind gemm(), chosen once per process: "avx512" (avx512_gemm.h) where the CPU has
// it, else "avx2" (avx2_gemm.h) where it has AVX2 and FMA, else "openblas" (the BLAS LibTorch
// itself calls). The environment variable GUIDEDRL_GEMM picks one: "auto" (that choice), "avx2"
// (where the CPU has it) or "blas"; any other value throws InputError.
const char* gemm_kernel_name();

// c[m, n] = op(a) · op(b) (+ c when `accumulate`), row-major; op(x) is xᵀ when trans_x. With
// either hand-written kernel, products of at most two columns, or else of at most two rows, take
// its narrow variant; the others of 3 to 16 columns stay on BLAS, which sums them in an order of
// its own (the committed results carry it) and whose tiles suit them better than a wide one. The
// two kernels sum every element in the same order, so their results are the same bit for bit.
void gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
          const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc);

// A layer: y[rows, out] = act(x[rows, in] · wᵀ + b) (`activate` false: bias only). Where a
// hand-written product runs it, the bias and a piecewise-linear activation are applied as it
// stores y.
void linear_forward(const float* x, int64_t rows, int64_t in, const float* w, const float* b,
                    int64_t out, bool activate, Activation activation, float* y);
// g ← g ⊙ act′ given the activation's output y, and db = Σ_rows g (unless db is null).
void activation_backward(float* g, const float* y, int64_t rows, int64_t out, bool activate,
                         Activation activation, float* db);
// out[i] = Σ_j h[i, j]² (in float, j in order).
void row_sums_of_squares(const float* h, int64_t rows, int64_t width, float* out);
// db = Σ_rows g, row after row from zero.
void bias_gradient(const float* g, int64_t rows, int64_t out, float* db);
// dw[out, in] = g[rows, out]ᵀ · x[rows, in].
void weight_gradient(const float* g, int64_t rows, int64_t out, const float* x, int64_t in,
                     float* dw);
// dx[rows, count] = g[rows, out] · w[:, first : first + count] (w has `in` columns).
void input_gradient(const float* g, int64_t rows, int64_t out, const float* w, int64_t in,
                    int64_t first, int64_t count, float* dx);
// dx[rows, in] = (g[rows, out] · w) ⊙ act′ given y[rows, in], the activated output that fed the
// layer: the gradient one layer further down, before its bias gradient. Fused as linear_forward.
void input_gradient_through_activation(const float* g, int64_t rows, int64_t out, const float* w,
                                       int64_t in, const float* y, Activation activation,
                                       float* dx);

}  // namespace guidedrl::dense
