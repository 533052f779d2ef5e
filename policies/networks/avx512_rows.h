#pragma once

#include <cstdint>

// Row-wise reductions with AVX-512, vectorised across rows so that each row keeps the scalar
// loop's order of summation (and so its exact result).
namespace guidedrl::dense {

// out[i] = Σ_j h[i, j]², summed over j in order from 0, as `sum += h * h` in float. Call only
// when avx512_available().
void avx512_row_sums_of_squares(const float* h, int64_t rows, int64_t width, float* out);

}  // namespace guidedrl::dense
