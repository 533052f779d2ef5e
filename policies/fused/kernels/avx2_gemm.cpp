#include "policies/fused/kernels/avx2_gemm.h"

#include <ATen/Parallel.h>
#include <immintrin.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "policies/fused/kernels/avx2_simd.h"
#include "policies/fused/parallel_in_turn.h"

namespace guidedrl::dense {

namespace {

// The register tile: 6 rows × 16 columns is 12 ymm accumulators, plus two for the packed row of
// op(b) and one broadcast of op(a), of the 16 registers. A 6 × 256 block of op(a) and a 256 × 16
// panel of op(b) fit a 32 KB L1 together.
constexpr int64_t kTileRows = 6;
constexpr int64_t kTileCols = 16;

// packed[p][kk][j] = b(k0 + kk, 16 p + j) of an untransposed b, zero beyond its n columns, for
// panels [p0, p1) at once, row by row of b: the reads run along b's rows, which the hardware
// prefetches from L3, where an update's operands mostly are (panel by panel, 2-5 % slower).
GUIDEDRL_AVX2 void pack_b_rows(const float* b, int64_t ldb, int64_t k0, int64_t kc, int64_t n,
                               int64_t p0, int64_t p1, float* packed) {
  const int64_t whole = std::min(p1, n / kTileCols), rest = p1 > n / kTileCols ? n % kTileCols : 0;
  const __m256i low = first_lanes8(rest), high = first_lanes8(rest - 8);
  for (int64_t kk = 0; kk < kc; ++kk) {
    const float* row = b + (k0 + kk) * ldb;
    for (int64_t p = p0; p < whole; ++p) {
      float* out = packed + (p * kc + kk) * kTileCols;
      _mm256_storeu_ps(out, _mm256_loadu_ps(row + p * kTileCols));
      _mm256_storeu_ps(out + 8, _mm256_loadu_ps(row + p * kTileCols + 8));
    }
    if (rest > 0) {
      float* out = packed + (whole * kc + kk) * kTileCols;
      const float* tail = row + whole * kTileCols;
      _mm256_storeu_ps(out, _mm256_maskload_ps(tail, low));
      _mm256_storeu_ps(out + 8,
                       rest > 8 ? _mm256_maskload_ps(tail + 8, high) : _mm256_setzero_ps());
    }
  }
}

// panel[kk][j] = op(b)(k0 + kk, j0 + j) = b[(j0 + j) ldb + k0 + kk] of a transposed b, zero beyond
// the last column: the panel's columns are rows of b.
GUIDEDRL_AVX2 void pack_transposed_b_panel(const float* b, int64_t ldb, int64_t k0, int64_t kc,
                                           int64_t j0, int64_t cols, float* panel) {
  const float* first = b + j0 * ldb + k0;
  transpose_rows8(first, ldb, cols, kc, panel, kTileCols, 8);
  if (cols > 8) {
    transpose_rows8(first + 8 * ldb, ldb, cols - 8, kc, panel + 8, kTileCols, 8);
    return;
  }
  for (int64_t kk = 0; kk < kc; ++kk)
    _mm256_storeu_ps(panel + kk * kTileCols + 8, _mm256_setzero_ps());
}

// block[kk][r] = op(a)(i0 + r, k0 + kk) = a[(k0 + kk) lda + i0 + r] of a transposed a, zero
// beyond the last row. Read in place instead, the tile's successive kk would be a's rows, 4 lda
// bytes apart, which fall into a few of the L1 sets (as an untransposed b's would).
GUIDEDRL_AVX2 void pack_a_block(const float* a, int64_t lda, int64_t i0, int64_t rows, int64_t k0,
                                int64_t kc, float* block) {
  const __m256i valid = first_lanes8(rows);
  for (int64_t kk = 0; kk < kc; ++kk) {
    const __m256 values = _mm256_maskload_ps(a + (k0 + kk) * lda + i0, valid);
    _mm256_storeu_ps(block + kk * kTileRows, values);  // two floats of spill, overwritten next
  }
}

// The lanes of a vector (all of them when `whole`: a masked load or store costs several times a
// plain one on AMD's CPUs).
GUIDEDRL_AVX2 inline __m256 load_lanes(const float* p, bool whole, __m256i lanes) {
  return whole ? _mm256_loadu_ps(p) : _mm256_maskload_ps(p, lanes);
}
GUIDEDRL_AVX2 inline void store_lanes(float* p, bool whole, __m256i lanes, __m256 v) {
  if (whole) {
    _mm256_storeu_ps(p, v);
  } else {
    _mm256_maskstore_ps(p, lanes, v);
  }
}

// The epilogue of one tile: `bias` and `y` point at its first column (and row).
struct TileEpilogue {
  Epilogue::Kind kind;
  const float* bias;
  const float* y;
  int64_t ldy;
  float slope;
};

// Eight elements of a row through the epilogue, with avx512_gemm.cpp's selects and operand orders
// (max(0, z), max(z, 0)), so that the results are bitwise those of the scalar loops.
GUIDEDRL_AVX2 inline __m256 finish(const TileEpilogue& e, __m256 value, __m256 bias, const float* y,
                                   bool whole, __m256i lanes) {
  using Kind = Epilogue::Kind;
  const __m256 zero = _mm256_setzero_ps();
  switch (e.kind) {
    case Kind::kNone:
      return value;
    case Kind::kBias:
      return _mm256_add_ps(value, bias);
    case Kind::kBiasLeakyRelu: {
      const __m256 z = _mm256_add_ps(value, bias);
      return _mm256_add_ps(_mm256_max_ps(zero, z),
                           _mm256_mul_ps(_mm256_set1_ps(e.slope), _mm256_min_ps(zero, z)));
    }
    case Kind::kBiasRelu:
      return _mm256_max_ps(_mm256_add_ps(value, bias), zero);
    case Kind::kLeakyReluDerivative: {
      const __m256 positive = _mm256_cmp_ps(load_lanes(y, whole, lanes), zero, _CMP_GT_OQ);
      return _mm256_mul_ps(
          value, _mm256_blendv_ps(_mm256_set1_ps(e.slope), _mm256_set1_ps(1.0f), positive));
    }
    case Kind::kReluDerivative: {
      const __m256 positive = _mm256_cmp_ps(load_lanes(y, whole, lanes), zero, _CMP_GT_OQ);
      return _mm256_and_ps(positive, value);
    }
  }
  return value;
}

// The tile's rows of op(a), element (r, kk) broadcast: from a block packed by pack_a_block, or
// in place from an untransposed a, whose rows are contiguous already: six sequential streams
// that packing would only copy (at 1-9 % of a product). With lda a multiple of 1024 floats the
// six rows would share L1 sets; the passes' widths are 16, 17 and 256.
class PackedRows {
 public:
  explicit PackedRows(const float* block) : block_(block) {}
  GUIDEDRL_AVX2 __m256 broadcast(int r, int64_t kk) const {
    return _mm256_broadcast_ss(block_ + kk * kTileRows + r);
  }

 private:
  const float* block_;
};

class InPlaceRows {
 public:
  // Tile rows past `rows` repeat the last one: read, never stored.
  InPlaceRows(const float* a, int64_t lda, int64_t rows) {
    for (int r = 0; r < kTileRows; ++r) start_[r] = a + std::min<int64_t>(r, rows - 1) * lda;
  }
  GUIDEDRL_AVX2 __m256 broadcast(int r, int64_t kk) const {
    return _mm256_broadcast_ss(start_[r] + kk);
  }

 private:
  const float* start_[kTileRows];
};

// c[rows, cols] (+)= op(a) rows · panel over kc, through the epilogue when there is one; the
// loops over the tile are unrolled so that the accumulators stay in registers.
template <class Rows>
GUIDEDRL_AVX2 void multiply_tile(int64_t kc, const Rows& a, const float* panel, float* c,
                                 int64_t ldc, int64_t rows, int64_t cols, bool accumulate,
                                 const TileEpilogue* epilogue) {
  // The tile's rows of c are fetched while the k loop runs, instead of when the stores (or the
  // accumulating loads) at its end need them: an update's outputs mostly come from L3. One-thread
  // updates on the Zen 3 VM took 0.98-1.00 times as long (LAC and SAC, timed interleaved in one
  // process). Rows of c need not start on a cache line, so a row's 16 floats may span two.
  for (int r = 0; r < kTileRows && r < rows; ++r) {
    _mm_prefetch(reinterpret_cast<const char*>(c + r * ldc), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(c + r * ldc + cols - 1), _MM_HINT_T0);
  }
  __m256 low[kTileRows], high[kTileRows];
#pragma GCC unroll 6
  for (int r = 0; r < kTileRows; ++r) low[r] = high[r] = _mm256_setzero_ps();
#pragma GCC unroll 4
  // Four steps of k per loop trip, the same sums: one-thread updates on the Zen 3 VM took
  // 0.985-1.005 times as long (LAC and SAC, timed interleaved in one process), about 1 % less in
  // most runs.
  for (int64_t kk = 0; kk < kc; ++kk) {
    const __m256 b_low = _mm256_loadu_ps(panel), b_high = _mm256_loadu_ps(panel + 8);
#pragma GCC unroll 6
    for (int r = 0; r < kTileRows; ++r) {
      const __m256 value = a.broadcast(r, kk);
      low[r] = _mm256_fmadd_ps(value, b_low, low[r]);
      high[r] = _mm256_fmadd_ps(value, b_high, high[r]);
    }
    panel += kTileCols;
  }
  const bool whole = cols == kTileCols;
  const __m256i low_lanes = first_lanes8(cols), high_lanes = first_lanes8(cols - 8);
  const bool biased = epilogue != nullptr && epilogue->bias != nullptr;
  const __m256 bias_low =
      biased ? load_lanes(epilogue->bias, whole, low_lanes) : _mm256_setzero_ps();
  const __m256 bias_high =
      biased && cols > 8 ? load_lanes(epilogue->bias + 8, whole, high_lanes) : _mm256_setzero_ps();
#pragma GCC unroll 6
  for (int r = 0; r < kTileRows; ++r) {
    if (r >= rows) break;
    float* row = c + r * ldc;
    if (accumulate) {  // the earlier depth blocks' sums, or c itself
      low[r] = _mm256_add_ps(low[r], load_lanes(row, whole, low_lanes));
      if (cols > 8) high[r] = _mm256_add_ps(high[r], load_lanes(row + 8, whole, high_lanes));
    }
    if (epilogue != nullptr) {
      const float* y = epilogue->y == nullptr ? nullptr : epilogue->y + r * epilogue->ldy;
      low[r] = finish(*epilogue, low[r], bias_low, y, whole, low_lanes);
      if (cols > 8) {
        high[r] = finish(*epilogue, high[r], bias_high, y == nullptr ? nullptr : y + 8, whole,
                         high_lanes);
      }
    }
    store_lanes(row, whole, low_lanes, low[r]);
    if (cols > 8) store_lanes(row + 8, whole, high_lanes, high[r]);
  }
}

}  // namespace

bool avx2_available() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }

void avx2_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc,
                const Epilogue& epilogue) {
  if (accumulate && epilogue.kind != Epilogue::Kind::kNone) {
    throw std::logic_error("avx2_sgemm: an epilogue needs a product that does not accumulate");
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
  // Every panel of op(b) is packed, also an untransposed b's: read in place, its rows 1 KB apart
  // fall into a few of the L1 sets and evict each other (a 256³ product at 0.72 of BLAS's speed
  // instead of 0.83).
  const auto pack_panels = [&](int64_t k0, int64_t kc, int64_t p0, int64_t p1) {
    if (!trans_b) {
      pack_b_rows(b, ldb, k0, kc, n, p0, p1, packed_b);
      return;
    }
    for (int64_t p = p0; p < p1; ++p) {
      pack_transposed_b_panel(b, ldb, k0, kc, p * kTileCols, std::min(kTileCols, n - p * kTileCols),
                              packed_b + p * kc * kTileCols);
    }
  };
  // Threads share c's row blocks where there are more than a megaflop's worth: below that, waking
  // a thread costs more. They take the blocks in turn (parallel_in_turn): on the Zen 3 VM a
  // two-thread LAC update took 0.87-1.01 times as long as with a fixed half each, the gain where
  // the machine was noisy. Where they share the blocks, they first share the packing of op(b)'s
  // panels: packed by one thread alone, the other spun in libgomp for 15 % of its time in a
  // two-thread update.
  const int64_t grain = std::max<int64_t>(1, 500'000 / (kTileRows * n * std::min(k, kDepthBlock)));
  const int64_t min_chunk = grain / 4;  // parallel_in_turn claims at least one block
  // The panels are packed on this thread alone unless the row blocks are shared.
  const int64_t pack_grain = blocks > grain ? 1 : panels;
  for (int64_t k0 = 0; k0 < k; k0 += kDepthBlock) {
    const int64_t kc = std::min(kDepthBlock, k - k0);
    at::parallel_for(0, panels, pack_grain,
                     [&](int64_t p0, int64_t p1) { pack_panels(k0, kc, p0, p1); });
    const bool add = accumulate || k0 > 0;
    const bool finishing = k0 + kc == k && epilogue.kind != Epilogue::Kind::kNone;
    parallel_in_turn(blocks, grain, min_chunk, [&](int64_t first, int64_t last) {
      for (int64_t block = first; block < last; ++block) {
        const int64_t i0 = block * kTileRows, rows = std::min(kTileRows, m - i0);
        const auto multiply_row_block = [&](const auto& rows_of_a) {
          for (int64_t p = 0; p < panels; ++p) {
            const int64_t j0 = p * kTileCols;
            const TileEpilogue tile{
                epilogue.kind, epilogue.bias == nullptr ? nullptr : epilogue.bias + j0,
                epilogue.y == nullptr ? nullptr : epilogue.y + i0 * epilogue.ldy + j0, epilogue.ldy,
                epilogue.slope};
            multiply_tile(kc, rows_of_a, packed_b + p * kc * kTileCols, c + i0 * ldc + j0, ldc,
                          rows, std::min(kTileCols, n - j0), add, finishing ? &tile : nullptr);
          }
        };
        if (trans_a) {
          // Two floats more: pack_a_block stores whole vectors of 8.
          thread_local std::vector<float> packed_a(kDepthBlock * kTileRows + 8 - kTileRows);
          pack_a_block(a, lda, i0, rows, k0, kc, packed_a.data());
          multiply_row_block(PackedRows(packed_a.data()));
        } else {
          multiply_row_block(InPlaceRows(a + i0 * lda + k0, lda, rows));
        }
      }
    });
  }
}

}  // namespace guidedrl::dense
