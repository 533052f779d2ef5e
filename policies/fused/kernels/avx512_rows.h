#pragma once

#include <cstdint>

// Reductions over rows and columns with AVX-512, vectorised so that each sum keeps the scalar
// loop's order of summation (and so its exact result).
namespace guidedrl::dense {

// out[i] = Σ_j h[i, j]², summed over j in order from 0, as `sum += h * h` in float. Call only
// when avx512_available().
void avx512_row_sums_of_squares(const float* h, int64_t rows, int64_t width, float* out);
// sums[j] += x[i, j] for i in order from 0, as `sums[j] += x[i * width + j]` row after row in
// float, with the sums held in registers. Call only when avx512_available().
void avx512_add_column_sums(const float* x, int64_t rows, int64_t width, float* sums);

}  // namespace guidedrl::dense
