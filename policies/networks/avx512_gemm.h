#pragma once

#include <cstdint>

// A single-precision matrix product with AVX-512 for the network passes' shapes. The environment
// pins OpenBLAS to its AVX2 ("Haswell") kernels, which run at that instruction set's peak on
// these machines; CPUs with two 512-bit FMA pipes do twice that (README "Speed").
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

// The depth blocks of the products: each element's sum over a block of k starts from zero and is
// then added to c (to the earlier blocks' sums). avx512_narrow_gemm.h sums in the same blocks.
constexpr int64_t kDepthBlock = 256;

// Whether the CPU has AVX-512F and the OS saves its registers.
bool avx512_available();

// c[m, n] = op(a)[m, k] · op(b)[k, n] (+ c when `accumulate`), row-major with leading dimensions;
// op(x) is xᵀ when trans_x, then the epilogue (which needs accumulate false). Call only when
// avx512_available(). Deterministic: each element sums over k in the same order whatever the
// shape or the thread count.
void avx512_sgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                  int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc,
                  const Epilogue& epilogue = {});

}  // namespace guidedrl::dense
