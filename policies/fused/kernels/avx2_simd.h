#pragma once

#include <immintrin.h>

#include <cstdint>

// Only the functions marked GUIDEDRL_AVX2 use AVX2 and FMA instructions, so that the rest of the
// program, and every inline function these files instantiate, still runs on CPUs without them.
#define GUIDEDRL_AVX2 __attribute__((target("avx2,fma")))

namespace guidedrl::dense {

// The mask of the first `count` of a vector's 8 lanes (all for count >= 8, none for count <= 0),
// for _mm256_maskload_ps and _mm256_maskstore_ps.
GUIDEDRL_AVX2 inline __m256i first_lanes8(int64_t count) {
  const __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const int clamped = count >= 8 ? 8 : count <= 0 ? 0 : static_cast<int>(count);
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(clamped), index);
}

// Transposes the 8 × 8 block in `rows` in place: afterwards rows[t][i] is the old rows[i][t].
GUIDEDRL_AVX2 inline void transpose_8x8(__m256 rows[8]) {
  __m256 t[8];
  for (int i = 0; i < 8; i += 2) {
    t[i] = _mm256_unpacklo_ps(rows[i], rows[i + 1]);
    t[i + 1] = _mm256_unpackhi_ps(rows[i], rows[i + 1]);
  }
  __m256 u[8];
  for (int i = 0; i < 8; i += 4) {
    u[i] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    u[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    u[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    u[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  // u[c] holds element c of rows 0..3 in its low half and element 4 + c in its high half; u[4 + c]
  // the same of rows 4..7.
  for (int c = 0; c < 4; ++c) {
    rows[c] = _mm256_permute2f128_ps(u[c], u[4 + c], 0x20);
    rows[4 + c] = _mm256_permute2f128_ps(u[c], u[4 + c], 0x31);
  }
}

// out[kk stride + j] = in[j ld + kk] for j < count (zero for count <= j < width) and kk < depth:
// `count` rows of a row-major matrix become columns, 8 × 8 at a time in registers. Each kk is
// stored as a whole vector of 8 (a masked store costs several times a plain one on AMD's CPUs),
// in order of kk: with width < 8 the spill into the next kk's place is overwritten by it, and
// `out` needs 8 - width floats of room after its last kk.
GUIDEDRL_AVX2 inline void transpose_rows8(const float* in, int64_t ld, int64_t count, int64_t depth,
                                          float* out, int64_t stride, int64_t width) {
  int64_t kk = 0;
  for (; kk + 8 <= depth; kk += 8) {
    __m256 rows[8];
    for (int j = 0; j < 8; ++j)
      rows[j] = j < count ? _mm256_loadu_ps(in + j * ld + kk) : _mm256_setzero_ps();
    transpose_8x8(rows);
    for (int t = 0; t < 8; ++t) _mm256_storeu_ps(out + (kk + t) * stride, rows[t]);
  }
  for (; kk < depth; ++kk) {
    for (int64_t j = 0; j < width; ++j) out[kk * stride + j] = j < count ? in[j * ld + kk] : 0.0f;
  }
}

}  // namespace guidedrl::dense
