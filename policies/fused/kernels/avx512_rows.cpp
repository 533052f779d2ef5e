#include "policies/fused/kernels/avx512_rows.h"

#include <immintrin.h>

#include "policies/fused/kernels/avx512_transpose.h"

namespace guidedrl::dense {

GUIDEDRL_AVX512 void avx512_row_sums_of_squares(const float* h, int64_t rows, int64_t width,
                                                float* out) {
  int64_t i0 = 0;
  // 16 rows at a time, one per lane: 16 × 16 blocks transposed so that a register holds one
  // column of the 16 rows.
  for (; i0 + 16 <= rows; i0 += 16) {
    __m512 sum = _mm512_setzero_ps();
    int64_t j = 0;
    for (; j + 16 <= width; j += 16) {
      __m512 block[16];
      for (int r = 0; r < 16; ++r) block[r] = _mm512_loadu_ps(h + (i0 + r) * width + j);
      transpose_16x16(block);
      for (int t = 0; t < 16; ++t) sum = _mm512_add_ps(sum, _mm512_mul_ps(block[t], block[t]));
    }
    _mm512_storeu_ps(out + i0, sum);
    for (int r = 0; r < 16; ++r) {
      for (int64_t jj = j; jj < width; ++jj) {
        const float x = h[(i0 + r) * width + jj];
        out[i0 + r] += x * x;
      }
    }
  }
  for (; i0 < rows; ++i0) {
    float sum = 0.0f;
    for (int64_t j = 0; j < width; ++j) sum += h[i0 * width + j] * h[i0 * width + j];
    out[i0] = sum;
  }
}

namespace {

// sums[j0, j0 + 16 kVectors) += Σ_i x[i, j0, j0 + 16 kVectors), row after row: kVectors
// independent chains of additions, the last vector's lanes masked to `last`.
template <int kVectors>
GUIDEDRL_AVX512 void add_column_block(const float* x, int64_t rows, int64_t width, int64_t j0,
                                      __mmask16 last, float* sums) {
  __mmask16 lanes[kVectors];
  __m512 sum[kVectors];
  for (int v = 0; v < kVectors; ++v) {
    lanes[v] = v + 1 == kVectors ? last : __mmask16(0xFFFF);
    sum[v] = _mm512_maskz_loadu_ps(lanes[v], sums + j0 + 16 * v);
  }
  for (int64_t i = 0; i < rows; ++i) {
    const float* row = x + i * width + j0;
    for (int v = 0; v < kVectors; ++v)
      sum[v] = _mm512_add_ps(sum[v], _mm512_maskz_loadu_ps(lanes[v], row + 16 * v));
  }
  for (int v = 0; v < kVectors; ++v) _mm512_mask_storeu_ps(sums + j0 + 16 * v, lanes[v], sum[v]);
}

}  // namespace

GUIDEDRL_AVX512 void avx512_add_column_sums(const float* x, int64_t rows, int64_t width,
                                            float* sums) {
  int64_t j0 = 0;
  for (; j0 + 128 <= width; j0 += 128) add_column_block<8>(x, rows, width, j0, 0xFFFF, sums);
  for (; j0 < width; j0 += 16)
    add_column_block<1>(x, rows, width, j0, first_lanes(width - j0), sums);
}

}  // namespace guidedrl::dense
