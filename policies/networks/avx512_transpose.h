#pragma once

#include <immintrin.h>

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

}  // namespace guidedrl::dense
