#include "policies/fused/kernels/avx512_narrow_gemm.h"

#include <algorithm>
#include <stdexcept>

#include "policies/fused/kernels/avx512_gemm.h"
#include "policies/fused/kernels/avx512_transpose.h"

namespace guidedrl::dense {

namespace {

// A block is 64 rows, four vectors of 16: with two columns that is eight independent chains,
// enough to cover the fused multiply-add's latency. op(a) is packed 64 deep at a time, so that
// the packed block (16 KB) stays in L1.
constexpr int64_t kGroups = 4;
constexpr int64_t kBlockRows = 16 * kGroups;
constexpr int64_t kDepthChunk = 64;

// packed[kk][r] = op(a)(i0 + r, k0 + kk) for r < rows, zero for rows <= r < kBlockRows.
GUIDEDRL_AVX512 void pack_rows(bool trans_a, const float* a, int64_t lda, int64_t i0, int64_t rows,
                               int64_t k0, int64_t kc, float* packed) {
  for (int64_t g = 0; g < kGroups; ++g) {
    const int64_t first = i0 + 16 * g, count = std::clamp<int64_t>(rows - 16 * g, 0, 16);
    float* out = packed + 16 * g;
    if (count == 0) {  // past the last row: zeros, without forming a pointer beyond a
      for (int64_t kk = 0; kk < kc; ++kk)
        _mm512_storeu_ps(out + kk * kBlockRows, _mm512_setzero_ps());
      continue;
    }
    if (trans_a) {  // op(a)(r, kk) = a[kk lda + r]: the group's rows are contiguous in a
      const __mmask16 valid = first_lanes(count);
      for (int64_t kk = 0; kk < kc; ++kk) {
        _mm512_storeu_ps(out + kk * kBlockRows,
                         _mm512_maskz_loadu_ps(valid, a + (k0 + kk) * lda + first));
      }
    } else {
      transpose_rows(a + first * lda + k0, lda, count, kc, out, kBlockRows, 0xFFFF);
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
GUIDEDRL_AVX512 void multiply_block(bool trans_a, bool trans_b, int64_t i0, int64_t rows, int64_t k,
                                    const float* a, int64_t lda, const float* b, int64_t ldb,
                                    bool accumulate, const Output& out, float* packed) {
  for (int64_t d0 = 0; d0 < k; d0 += kDepthBlock) {
    const int64_t depth_end = std::min(k, d0 + kDepthBlock);
    __m512 sum[kGroups][kColumns];
    for (auto& group : sum) {
      for (auto& column : group) column = _mm512_setzero_ps();
    }
    for (int64_t k0 = d0; k0 < depth_end; k0 += kDepthChunk) {
      const int64_t kc = std::min(kDepthChunk, depth_end - k0);
      pack_rows(trans_a, a, lda, i0, rows, k0, kc, packed);
      for (int64_t kk = 0; kk < kc; ++kk) {
        __m512 b_value[kColumns];
        for (int j = 0; j < kColumns; ++j) {
          b_value[j] = _mm512_set1_ps(trans_b ? b[j * ldb + k0 + kk] : b[(k0 + kk) * ldb + j]);
        }
#pragma GCC unroll 4
        for (int g = 0; g < kGroups; ++g) {
          const __m512 column = _mm512_loadu_ps(packed + kk * kBlockRows + 16 * g);
          for (int j = 0; j < kColumns; ++j)
            sum[g][j] = _mm512_fmadd_ps(column, b_value[j], sum[g][j]);
        }
      }
    }
    const bool add = accumulate || d0 > 0;
    alignas(64) float lanes[16];
    for (int g = 0; g < kGroups; ++g) {
      const int64_t first = i0 + 16 * g, count = std::min<int64_t>(rows - 16 * g, 16);
      for (int j = 0; j < kColumns; ++j) {
        _mm512_store_ps(lanes, sum[g][j]);
        for (int64_t r = 0; r < count; ++r) {
          float& element = out.at(first + r, j);
          element = add ? lanes[r] + element : lanes[r];
        }
      }
    }
  }
}

}  // namespace

void avx512_narrow_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k,
                         const float* a, int64_t lda, const float* b, int64_t ldb, bool accumulate,
                         float* c, int64_t ldc, bool transposed_c) {
  if (n > kNarrowMaxWidth) throw std::logic_error("avx512_narrow_sgemm: too many columns");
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
  alignas(64) float packed[kDepthChunk * kBlockRows];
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
