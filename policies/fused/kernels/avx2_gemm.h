#pragma once

#include <cstdint>

#include "policies/fused/kernels/simd_gemm.h"

// The network passes' matrix product with AVX2 and FMA, for CPUs that have those but not AVX-512
// (AMD Zen 1 to 3, Intel's from Haswell on without AVX-512). It sums each element as
// avx512_gemm.h does, so that its products are the same bit for bit on either kind of CPU.
namespace guidedrl::dense {

// Whether the CPU has AVX2 and FMA and the OS saves their registers.
bool avx2_available();

// c[m, n] = op(a)[m, k] · op(b)[k, n] (+ c when `accumulate`), row-major with leading dimensions;
// op(x) is xᵀ when trans_x, then the epilogue (which needs accumulate false). Call only when
// avx2_available(). Each element is a chain of fused multiply-adds over k in order from zero per
// kDepthBlock, added to c: avx512_sgemm's order, whatever the shape or the thread count.
void avx2_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc,
                const Epilogue& epilogue = {});

}  // namespace guidedrl::dense
