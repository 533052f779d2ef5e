#pragma once

#include <cstdint>

#include "policies/fused/kernels/simd_gemm.h"

// avx2_gemm.h's product for one or two columns (or rows, as a transpose), where its 16-column
// tile would compute mostly zeros: 32 rows as four vectors, eight independent chains.
namespace guidedrl::dense {

// c[m, n] = op(a)[m, k] · op(b)[k, n] (+ c when `accumulate`) for n <= kNarrowMaxWidth,
// row-major with leading dimensions (c column-major, c[j ldc + i], when transposed_c). Call only
// when avx2_available(). Each element sums in avx2_sgemm's (and avx512_sgemm's) order.
void avx2_narrow_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                       int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c,
                       int64_t ldc, bool transposed_c = false);

}  // namespace guidedrl::dense
