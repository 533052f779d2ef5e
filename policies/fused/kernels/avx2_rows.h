#pragma once

#include <cstdint>

// avx512_rows.h's row sums of squares with AVX2, in the scalar loop's order of summation.
namespace guidedrl::dense {

// out[i] = Σ_j h[i, j]², summed over j in order from 0, as `sum += h * h` in float. Call only
// when avx2_available().
void avx2_row_sums_of_squares(const float* h, int64_t rows, int64_t width, float* out);

}  // namespace guidedrl::dense
