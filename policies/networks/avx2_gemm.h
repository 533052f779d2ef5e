#pragma once

#include <cstdint>

#include "policies/networks/simd_gemm.h"

// The network passes' matrix product with AVX2 and FMA, for CPUs without AVX-512 (AMD Zen 2 and
// 3, Intel before Skylake-SP). It sums each element as avx512_gemm.h does, so that a run gives
// the same numbers on either kind of CPU.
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

// avx2_sgemm for n <= kNarrowMaxWidth (c column-major, c[j ldc + i], when transposed_c), where a
// 16-column tile would compute mostly zeros: 32 rows as four vectors, eight independent chains.
void avx2_narrow_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                       int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c,
                       int64_t ldc, bool transposed_c = false);

// out[i] = Σ_j h[i, j]², summed over j in order from 0, as `sum += h * h` in float.
void avx2_row_sums_of_squares(const float* h, int64_t rows, int64_t width, float* out);

}  // namespace guidedrl::dense
