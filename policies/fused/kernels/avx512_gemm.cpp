#include "policies/fused/kernels/avx512_gemm.h"

#include <ATen/Parallel.h>
#include <immintrin.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "policies/fused/kernels/avx512_transpose.h"

namespace guidedrl::dense {

namespace {

// The register tile: 12 rows × 32 columns is 24 zmm accumulators, plus two for the packed row of
// op(b) and one broadcast of op(a). Depth blocks of 256 (kDepthBlock) keep a 12 × 256 block of
// op(a) and a 256 × 32 panel of op(b) in L1 together.
constexpr int64_t kTileRows = 12;
constexpr int64_t kTileCols = 32;

// panel[kk][j] = op(b)(k0 + kk, j0 + j), zero beyond the last column.
GUIDEDRL_AVX512 void pack_b_panel(bool trans_b, const float* b, int64_t ldb, int64_t k0, int64_t kc,
                                  int64_t j0, int64_t cols, float* panel) {
  if (!trans_b) {
    const __mmask16 low = first_lanes(cols), high = first_lanes(cols - 16);
    for (int64_t kk = 0; kk < kc; ++kk) {
      const float* row = b + (k0 + kk) * ldb + j0;
      _mm512_storeu_ps(panel + kk * kTileCols, _mm512_maskz_loadu_ps(low, row));
      _mm512_storeu_ps(panel + kk * kTileCols + 16, _mm512_maskz_loadu_ps(high, row + 16));
    }
    return;
  }
  // op(b)(kk, j) = b[j ldb + kk]: the panel's columns are rows of b.
  const float* first = b + j0 * ldb + k0;
  transpose_rows(first, ldb, cols, kc, panel, kTileCols, 0xFFFF);
  transpose_rows(first + 16 * ldb, ldb, cols - 16, kc, panel + 16, kTileCols, 0xFFFF);
}

// block[kk][r] = op(a)(i0 + r, k0 + kk), zero beyond the last row.
GUIDEDRL_AVX512 void pack_a_block(bool trans_a, const float* a, int64_t lda, int64_t i0,
                                  int64_t rows, int64_t k0, int64_t kc, float* block) {
  const __mmask16 tile = first_lanes(kTileRows);
  if (trans_a) {
    // op(a)(r, kk) = a[kk lda + r]: the tile's rows are contiguous in a.
    const __mmask16 valid = first_lanes(rows);
    for (int64_t kk = 0; kk < kc; ++kk) {
      const __m512 values = _mm512_maskz_loadu_ps(valid, a + (k0 + kk) * lda + i0);
      _mm512_mask_storeu_ps(block + kk * kTileRows, tile, values);
    }
    return;
  }
  transpose_rows(a + i0 * lda + k0, lda, rows, kc, block, kTileRows, tile);
}

// The epilogue of one tile: `bias` and `y` point at its first column (and row).
struct TileEpilogue {
  Epilogue::Kind kind;
  const float* bias;
  const float* y;
  int64_t ldy;
  float slope;
};

// One row of a tile through the epilogue: the selects and operand orders are those of the scalar
// loops in dense_kernels.cpp (std::max(z, 0) is max_ps(0, z)), so the results are bitwise theirs.
GUIDEDRL_AVX512 inline __m512 finish(const TileEpilogue& e, __m512 value, __m512 bias,
                                     const float* y, __mmask16 lanes) {
  using Kind = Epilogue::Kind;
  const __m512 zero = _mm512_setzero_ps();
  switch (e.kind) {
    case Kind::kNone:
      return value;
    case Kind::kBias:
      return _mm512_add_ps(value, bias);
    case Kind::kBiasLeakyRelu: {
      const __m512 z = _mm512_add_ps(value, bias);
      return _mm512_add_ps(_mm512_max_ps(zero, z),
                           _mm512_mul_ps(_mm512_set1_ps(e.slope), _mm512_min_ps(zero, z)));
    }
    case Kind::kBiasRelu:
      return _mm512_max_ps(_mm512_add_ps(value, bias), zero);
    case Kind::kLeakyReluDerivative: {
      const __mmask16 positive =
          _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(lanes, y), zero, _CMP_GT_OQ);
      return _mm512_mul_ps(
          value, _mm512_mask_blend_ps(positive, _mm512_set1_ps(e.slope), _mm512_set1_ps(1.0f)));
    }
    case Kind::kReluDerivative: {
      const __mmask16 positive =
          _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(lanes, y), zero, _CMP_GT_OQ);
      return _mm512_maskz_mov_ps(positive, value);
    }
  }
  return value;
}

// c[rows, cols] (+)= block · panel over kc, the panel's rows `panel_stride` apart, through the
// epilogue when there is one; the loops over the tile are unrolled so that the accumulators stay
// in registers.
GUIDEDRL_AVX512 void multiply_tile(int64_t kc, const float* block, const float* panel,
                                   int64_t panel_stride, float* c, int64_t ldc, int64_t rows,
                                   int64_t cols, bool accumulate, const TileEpilogue* epilogue) {
  __m512 low[kTileRows], high[kTileRows];
#pragma GCC unroll 12
  for (int r = 0; r < kTileRows; ++r) low[r] = high[r] = _mm512_setzero_ps();
  for (int64_t kk = 0; kk < kc; ++kk) {
    const __m512 b_low = _mm512_loadu_ps(panel), b_high = _mm512_loadu_ps(panel + 16);
#pragma GCC unroll 12
    for (int r = 0; r < kTileRows; ++r) {
      const __m512 a = _mm512_set1_ps(block[r]);
      low[r] = _mm512_fmadd_ps(a, b_low, low[r]);
      high[r] = _mm512_fmadd_ps(a, b_high, high[r]);
    }
    block += kTileRows;
    panel += panel_stride;
  }
  const __mmask16 low_lanes = first_lanes(cols), high_lanes = first_lanes(cols - 16);
  if (epilogue != nullptr) {
    const bool biased = epilogue->bias != nullptr;
    const __m512 bias_low =
        biased ? _mm512_maskz_loadu_ps(low_lanes, epilogue->bias) : _mm512_setzero_ps();
    const __m512 bias_high =
        biased ? _mm512_maskz_loadu_ps(high_lanes, epilogue->bias + 16) : _mm512_setzero_ps();
    for (int r = 0; r < kTileRows && r < rows; ++r) {
      const float* y = epilogue->y == nullptr ? nullptr : epilogue->y + r * epilogue->ldy;
      float* row = c + r * ldc;
      if (accumulate) {  // the earlier depth blocks' sums
        low[r] = _mm512_add_ps(low[r], _mm512_maskz_loadu_ps(low_lanes, row));
        high[r] = _mm512_add_ps(high[r], _mm512_maskz_loadu_ps(high_lanes, row + 16));
      }
      _mm512_mask_storeu_ps(row, low_lanes, finish(*epilogue, low[r], bias_low, y, low_lanes));
      _mm512_mask_storeu_ps(
          row + 16, high_lanes,
          finish(*epilogue, high[r], bias_high, y == nullptr ? nullptr : y + 16, high_lanes));
    }
    return;
  }
#pragma GCC unroll 12
  for (int r = 0; r < kTileRows; ++r) {
    if (r >= rows) break;
    float* row = c + r * ldc;
    if (accumulate) {
      low[r] = _mm512_add_ps(low[r], _mm512_maskz_loadu_ps(low_lanes, row));
      high[r] = _mm512_add_ps(high[r], _mm512_maskz_loadu_ps(high_lanes, row + 16));
    }
    _mm512_mask_storeu_ps(row, low_lanes, low[r]);
    _mm512_mask_storeu_ps(row + 16, high_lanes, high[r]);
  }
}

}  // namespace

bool avx512_available() { return __builtin_cpu_supports("avx512f"); }

void avx512_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                  int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc,
                  const Epilogue& epilogue) {
  if (accumulate && epilogue.kind != Epilogue::Kind::kNone) {
    throw std::logic_error("avx512_sgemm: an epilogue needs a product that does not accumulate");
  }
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate) {
      for (int64_t i = 0; i < m; ++i) std::fill(c + i * ldc, c + i * ldc + n, 0.0f);
    }
    return;
  }
  const int64_t panels = (n + kTileCols - 1) / kTileCols;
  const int64_t blocks = (m + kTileRows - 1) / kTileRows;
  // Grown once to the largest product; the passes call this thousands of times per second.
  thread_local std::vector<float> packed_b_buffer;
  packed_b_buffer.resize(
      std::max<size_t>(packed_b_buffer.size(), panels * kDepthBlock * kTileCols));
  // The workers see the caller's buffer through this pointer (a thread_local is per thread).
  float* const packed_b = packed_b_buffer.data();
  // Row blocks of about a megaflop per thread: below that, waking a thread costs more.
  const int64_t grain = std::max<int64_t>(1, 500'000 / (kTileRows * n * std::min(k, kDepthBlock)));
  // A full-width panel of an untransposed b is read in place: its rows are already contiguous.
  const auto in_place = [&](int64_t p) { return !trans_b && n - p * kTileCols >= kTileCols; };
  for (int64_t k0 = 0; k0 < k; k0 += kDepthBlock) {
    const int64_t kc = std::min(kDepthBlock, k - k0);
    for (int64_t p = 0; p < panels; ++p) {
      if (in_place(p)) continue;
      pack_b_panel(trans_b, b, ldb, k0, kc, p * kTileCols, std::min(kTileCols, n - p * kTileCols),
                   packed_b + p * kc * kTileCols);
    }
    const bool add = accumulate || k0 > 0;
    const bool finishing = k0 + kc == k && epilogue.kind != Epilogue::Kind::kNone;
    at::parallel_for(0, blocks, grain, [&](int64_t first, int64_t last) {
      thread_local std::vector<float> packed_a(kDepthBlock * kTileRows);
      for (int64_t block = first; block < last; ++block) {
        const int64_t i0 = block * kTileRows, rows = std::min(kTileRows, m - i0);
        pack_a_block(trans_a, a, lda, i0, rows, k0, kc, packed_a.data());
        for (int64_t p = 0; p < panels; ++p) {
          const bool direct = in_place(p);
          const float* panel =
              direct ? b + k0 * ldb + p * kTileCols : packed_b + p * kc * kTileCols;
          const int64_t j0 = p * kTileCols;
          const TileEpilogue tile{
              epilogue.kind, epilogue.bias == nullptr ? nullptr : epilogue.bias + j0,
              epilogue.y == nullptr ? nullptr : epilogue.y + i0 * epilogue.ldy + j0, epilogue.ldy,
              epilogue.slope};
          multiply_tile(kc, packed_a.data(), panel, direct ? ldb : kTileCols, c + i0 * ldc + j0,
                        ldc, rows, std::min(kTileCols, n - j0), add, finishing ? &tile : nullptr);
        }
      }
    });
  }
}

}  // namespace guidedrl::dense
