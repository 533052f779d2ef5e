#pragma once

#include <cstdint>

// What the hand-written products (avx512_gemm.h, avx2_gemm.h and their narrow variants) share, so
// that each element of a product sums in the same order on either instruction set and results
// stand bit for bit from one CPU to the other.
namespace guidedrl::dense {

// What the product applies to each element of c as it stores the finished sum, so that a layer's
// bias and activation, or the activation's derivative in a backward pass, cost no pass of their
// own over c. The arithmetic is that of dense_kernels' separate loops, bit for bit.
struct Epilogue {
  enum class Kind {
    kNone,
    kBias,                 // c[i, j] += bias[j]
    kBiasLeakyRelu,        // then max(z, 0) + slope min(z, 0)
    kBiasRelu,             // then z > 0 ? z : 0
    kLeakyReluDerivative,  // c[i, j] *= y[i, j] > 0 ? 1 : slope
    kReluDerivative,       // c[i, j] = y[i, j] > 0 ? c[i, j] : 0
  };
  Kind kind = Kind::kNone;
  const float* bias = nullptr;  // [n]
  const float* y = nullptr;     // an activation's output [m, n], leading dimension ldy
  int64_t ldy = 0;
  float slope = 0.0f;
};

// The depth blocks of the products: each element's sum over a block of k is a chain of fused
// multiply-adds over k in order from zero, and is then added to c (to the earlier blocks' sums).
constexpr int64_t kDepthBlock = 256;

// The most columns the narrow kernels take (dense::gemm also sends them products of at most this
// many rows, as their transposes).
constexpr int64_t kNarrowMaxWidth = 2;

}  // namespace guidedrl::dense
