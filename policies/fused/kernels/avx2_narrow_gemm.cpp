#include "policies/fused/kernels/avx2_narrow_gemm.h"

#include <immintrin.h>

#include <algorithm>
#include <stdexcept>

#include "policies/fused/kernels/avx2_simd.h"

namespace guidedrl::dense {

namespace {

// A block is 32 rows, four vectors of 8: with two columns that is eight independent chains,
// enough to cover the fused multiply-add's latency. op(a) is packed 64 deep at a time, so that
// the packed block (8 KB) stays in L1.
constexpr int64_t kGroups = 4;
constexpr int64_t kBlockRows = 8 * kGroups;
constexpr int64_t kDepthChunk = 64;

// packed[kk][r] = op(a)(i0 + r, k0 + kk) for r < rows, zero for rows <= r < kBlockRows.
GUIDEDRL_AVX2 void pack_rows(bool trans_a, const float* a, int64_t lda, int64_t i0, int64_t rows,
                             int64_t k0, int64_t kc, float* packed) {
  for (int64_t g = 0; g < kGroups; ++g) {
    const int64_t first = i0 + 8 * g, count = std::clamp<int64_t>(rows - 8 * g, 0, 8);
    float* out = packed + 8 * g;
    if (count == 0) {  // past the last row: zeros, without forming a pointer beyond a
      for (int64_t kk = 0; kk < kc; ++kk)
        _mm256_storeu_ps(out + kk * kBlockRows, _mm256_setzero_ps());
      continue;
    }
    if (trans_a) {  // op(a)(r, kk) = a[kk lda + r]: the group's rows are contiguous in a
      const __m256i valid = first_lanes8(count);
      for (int64_t kk = 0; kk < kc; ++kk) {
        _mm256_storeu_ps(out + kk * kBlockRows,
                         _mm256_maskload_ps(a + (k0 + kk) * lda + first, valid));
      }
    } else {
      transpose_rows8(a + first * lda + k0, lda, count, kc, out, kBlockRows, 8);
    }
  }
}

// Where element (i, j) of the product is stored: c[i ldc + j], or c[j ldc + i] when transposed.
struct Output {
  float* c;
  int64_t ldc;
  bool transposed;
  float& at(int64_t i, int64_t j) const { return transposed ? c[j * ldc + i] : c[i * ldc + j]; }
};

template <int kColumns>
GUIDEDRL_AVX2 void multiply_block(bool trans_a, bool trans_b, int64_t i0, int64_t rows, int64_t k,
                                  const float* a, int64_t lda, const float* b, int64_t ldb,
                                  bool accumulate, const Output& out, float* packed) {
  for (int64_t d0 = 0; d0 < k; d0 += kDepthBlock) {
    const int64_t depth_end = std::min(k, d0 + kDepthBlock);
    __m256 sum[kGroups][kColumns];
    for (auto& group : sum) {
      for (auto& column : group) column = _mm256_setzero_ps();
    }
    for (int64_t k0 = d0; k0 < depth_end; k0 += kDepthChunk) {
      const int64_t kc = std::min(kDepthChunk, depth_end - k0);
      pack_rows(trans_a, a, lda, i0, rows, k0, kc, packed);
      for (int64_t kk = 0; kk < kc; ++kk) {
        __m256 b_value[kColumns];
        for (int j = 0; j < kColumns; ++j) {
          b_value[j] = _mm256_set1_ps(trans_b ? b[j * ldb + k0 + kk] : b[(k0 + kk) * ldb + j]);
        }
#pragma GCC unroll 4
        for (int g = 0; g < kGroups; ++g) {
          const __m256 column = _mm256_loadu_ps(packed + kk * kBlockRows + 8 * g);
          for (int j = 0; j < kColumns; ++j)
            sum[g][j] = _mm256_fmadd_ps(column, b_value[j], sum[g][j]);
        }
      }
    }
    const bool add = accumulate || d0 > 0;
    alignas(32) float lanes[8];
    for (int g = 0; g < kGroups; ++g) {
      const int64_t first = i0 + 8 * g, count = std::min<int64_t>(rows - 8 * g, 8);
      for (int j = 0; j < kColumns; ++j) {
        _mm256_store_ps(lanes, sum[g][j]);
        for (int64_t r = 0; r < count; ++r) {
          float& element = out.at(first + r, j);
          element = add ? lanes[r] + element : lanes[r];
        }
      }
    }
  }
}

}  // namespace

void avx2_narrow_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                       int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c,
                       int64_t ldc, bool transposed_c) {
  if (n > kNarrowMaxWidth) throw std::logic_error("avx2_narrow_sgemm: too many columns");
  if (m == 0 || n == 0) return;
  const Output out{c, ldc, transposed_c};
  if (k == 0) {
    if (!accumulate) {
      for (int64_t i = 0; i < m; ++i) {
        for (int64_t j = 0; j < n; ++j) out.at(i, j) = 0.0f;
      }
    }
    return;
  }
  alignas(32) float packed[kDepthChunk * kBlockRows];
  for (int64_t i0 = 0; i0 < m; i0 += kBlockRows) {
    const int64_t rows = std::min(kBlockRows, m - i0);
    if (n == 1) {
      multiply_block<1>(trans_a, trans_b, i0, rows, k, a, lda, b, ldb, accumulate, out, packed);
    } else {
      multiply_block<2>(trans_a, trans_b, i0, rows, k, a, lda, b, ldb, accumulate, out, packed);
    }
  }
}

}  // namespace guidedrl::dense
