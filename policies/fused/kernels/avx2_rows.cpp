#include "policies/fused/kernels/avx2_rows.h"

#include <immintrin.h>

#include "policies/fused/kernels/avx2_simd.h"

namespace guidedrl::dense {

GUIDEDRL_AVX2 void avx2_row_sums_of_squares(const float* h, int64_t rows, int64_t width,
                                            float* out) {
  int64_t i0 = 0;
  // 8 rows at a time, one per lane: 8 × 8 blocks transposed so that a register holds one column
  // of the 8 rows.
  for (; i0 + 8 <= rows; i0 += 8) {
    __m256 sum = _mm256_setzero_ps();
    int64_t j = 0;
    for (; j + 8 <= width; j += 8) {
      __m256 block[8];
      for (int r = 0; r < 8; ++r) block[r] = _mm256_loadu_ps(h + (i0 + r) * width + j);
      transpose_8x8(block);
      for (int t = 0; t < 8; ++t) sum = _mm256_add_ps(sum, _mm256_mul_ps(block[t], block[t]));
    }
    _mm256_storeu_ps(out + i0, sum);
    for (int r = 0; r < 8; ++r) {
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

}  // namespace guidedrl::dense
