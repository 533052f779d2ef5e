#pragma once

#include <immintrin.h>

#include <cstdint>

// Only the functions marked GUIDEDRL_AVX512 use AVX-512 instructions, so that the rest of the
// program, and every inline function these files instantiate, still runs on CPUs without them.
#define GUIDEDRL_AVX512 __attribute__((target("avx512f,fma")))

namespace guidedrl::dense {

// Transposes the 16 × 16 block in `rows` in place: afterwards rows[t][i] is the old rows[i][t].
GUIDEDRL_AVX512 inline void transpose_16x16(__m512 rows[16]) {
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(rows[i], rows[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(rows[i], rows[i + 1]);
  }
  for (int i = 0; i < 16; i += 4) {
    rows[i] = _mm512_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    rows[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    rows[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    rows[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  // rows[4q + c] now holds, in 128-bit lane l, element c of rows 4q..4q+3 at columns 4l..4l+3.
  for (int q = 0; q < 2; ++q) {
    for (int c = 0; c < 4; ++c) {
      t[8 * q + c] = _mm512_shuffle_f32x4(rows[8 * q + c], rows[8 * q + 4 + c], 0x88);
      t[8 * q + 4 + c] = _mm512_shuffle_f32x4(rows[8 * q + c], rows[8 * q + 4 + c], 0xdd);
    }
  }
  for (int c = 0; c < 8; ++c) {
    rows[c] = _mm512_shuffle_f32x4(t[c], t[8 + c], 0x88);
    rows[8 + c] = _mm512_shuffle_f32x4(t[c], t[8 + c], 0xdd);
  }
}

GUIDEDRL_AVX512 inline __mmask16 first_lanes(int64_t count) {
  return count >= 16 ? __mmask16(0xFFFF) : count <= 0 ? __mmask16(0) : __mmask16((1u << count) - 1);
}

// out[kk stride + j] = in[j ld + kk] for j < count (zero for count <= j < 16) and kk < depth:
// `count` rows of a row-major matrix become columns, 16 × 16 at a time in registers.
GUIDEDRL_AVX512 inline void transpose_rows(const float* in, int64_t ld, int64_t count,
                                           int64_t depth, float* out, int64_t stride,
                                           __mmask16 store_lanes) {
  int64_t kk = 0;
  for (; kk + 16 <= depth; kk += 16) {
    __m512 rows[16];
    for (int j = 0; j < 16; ++j) {
      rows[j] = j < count ? _mm512_loadu_ps(in + j * ld + kk) : _mm512_setzero_ps();
    }
    transpose_16x16(rows);
    for (int t = 0; t < 16; ++t)
      _mm512_mask_storeu_ps(out + (kk + t) * stride, store_lanes, rows[t]);
  }
  for (; kk < depth; ++kk) {
    for (int64_t j = 0; j < 16 && (store_lanes >> j & 1); ++j) {
      out[kk * stride + j] = j < count ? in[j * ld + kk] : 0.0f;
    }
  }
}

}  // namespace guidedrl::dense
