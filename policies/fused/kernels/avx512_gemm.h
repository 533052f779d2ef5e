#pragma once

#include <cstdint>

#include "policies/fused/kernels/simd_gemm.h"

// A single-precision matrix product with AVX-512 for the network passes' shapes. The environment
// pins OpenBLAS to its AVX2 ("Haswell") kernels, which run at that instruction set's peak on
// these machines; CPUs with two 512-bit FMA pipes do twice that (README "Speed").
namespace guidedrl::dense {

// Whether the CPU has AVX-512F and the OS saves its registers.
bool avx512_available();

// c[m, n] = op(a)[m, k] · op(b)[k, n] (+ c when `accumulate`), row-major with leading dimensions;
// op(x) is xᵀ when trans_x, then the epilogue (which needs accumulate false). Call only when
// avx512_available(). Deterministic: each element sums over k in the same order whatever the
// shape or the thread count.
void avx512_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                  int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc,
                  const Epilogue& epilogue = {});

}  // namespace guidedrl::dense
