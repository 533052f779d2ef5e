#pragma once

#include <cstdint>

#include "policies/fused/kernels/simd_gemm.h"

// A single-precision matrix product with AVX-512 for products of one or two columns (the
// actor's heads of one action, an action's column of an input gradient), where the 32-column
// tile of avx512_gemm.h would compute 30 zero columns and BLAS spends most of its time in call
// overhead and packing.
namespace guidedrl::dense {

// c[m, n] = op(a)[m, k] · op(b)[k, n] (+ c when `accumulate`) for n <= kNarrowMaxWidth,
// row-major with leading dimensions (c column-major, c[j ldc + i], when transposed_c); op(x) is
// xᵀ when trans_x. Call only when avx512_available(). Each element sums in avx512_sgemm's order
// (fused multiply-adds over k in order from zero, added to c in blocks of kDepthBlock): so a
// product with at most two rows may be computed transposed, and results stand bit for bit.
// OpenBLAS sums these widths in the same order up to a depth of 256, the networks' widths.
void avx512_narrow_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k,
                         const float* a, int64_t lda, const float* b, int64_t ldb, bool accumulate,
                         float* c, int64_t ldc, bool transposed_c = false);

}  // namespace guidedrl::dense
