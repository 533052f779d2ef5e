// The network passes' matrix product: the AVX-512 and AVX2 kernels and the dispatching dense::gemm
// against a double-precision reference, for every transpose, ragged edges, several depth blocks
// and accumulation, and bitwise the same on one thread and two; both kernels bitwise one
// documented order of summation, so that they agree; each narrow kernel bitwise its wide one; the
// element-wise kernels bitwise their scalar loops.
#include <ATen/Parallel.h>
#include <torch/torch.h>  // before Catch: c10 defines a CHECK of its own

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "policies/fused/kernels/avx2_gemm.h"
#include "policies/fused/kernels/avx2_narrow_gemm.h"
#include "policies/fused/kernels/avx512_gemm.h"
#include "policies/fused/kernels/avx512_narrow_gemm.h"
#include "policies/fused/kernels/dense_kernels.h"

using namespace guidedrl::dense;
using guidedrl::Activation;

namespace {

// The hand-written wide kernels without an epilogue, as Products.
void avx512_product(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                    int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c,
                    int64_t ldc) {
  avx512_sgemm(trans_a, trans_b, m, n, k, a, lda, b, ldb, accumulate, c, ldc);
}
void avx2_product(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                  int64_t lda, const float* b, int64_t ldb, bool accumulate, float* c,
                  int64_t ldc) {
  avx2_sgemm(trans_a, trans_b, m, n, k, a, lda, b, ldb, accumulate, c, ldc);
}

struct Problem {
  bool trans_a, trans_b;
  int64_t m, n, k, lda, ldb, ldc;
  std::vector<float> a, b, c;

  // With `padded`, leading dimensions wider than the matrices, as for the passes' column slices;
  // without, a and b end at their last element, so that a read past them has nothing to hit.
  Problem(bool ta, bool tb, int64_t m_, int64_t n_, int64_t k_, unsigned seed, bool padded = true)
      : trans_a(ta), trans_b(tb), m(m_), n(n_), k(k_) {
    lda = (ta ? m : k) + (padded ? 3 : 0);
    ldb = (tb ? k : n) + (padded ? 5 : 0);
    ldc = n + 2;
    std::mt19937 engine(seed);
    std::normal_distribution<float> normal;
    a.resize((ta ? k : m) * lda);
    b.resize((tb ? n : k) * ldb);
    c.resize((m + 1) * ldc);  // a guard row after the last
    for (auto* v : {&a, &b, &c})
      for (float& x : *v) x = normal(engine);
  }
  double op_a(int64_t i, int64_t p) const { return trans_a ? a[p * lda + i] : a[i * lda + p]; }
  double op_b(int64_t p, int64_t j) const { return trans_b ? b[j * ldb + p] : b[p * ldb + j]; }

  // The worst |computed - exact| over c in units of |c| + Σ_p |op(a) op(b)| (float rounding of a
  // k-term sum stays well below k · 2⁻²⁴ of that), and whether c's padding columns and the guard
  // row after it are untouched.
  std::pair<double, bool> error(const std::vector<float>& computed, bool accumulate) const {
    double worst = 0.0;
    bool padding_kept = true;
    for (int64_t j = 0; j < ldc; ++j)
      padding_kept = padding_kept && computed[m * ldc + j] == c[m * ldc + j];
    for (int64_t i = 0; i < m; ++i) {
      for (int64_t j = 0; j < ldc; ++j) {
        const float got = computed[i * ldc + j];
        if (j >= n) {
          padding_kept = padding_kept && got == c[i * ldc + j];
          continue;
        }
        double exact = accumulate ? c[i * ldc + j] : 0.0, scale = std::abs(exact);
        for (int64_t p = 0; p < k; ++p) {
          exact += op_a(i, p) * op_b(p, j);
          scale += std::abs(op_a(i, p) * op_b(p, j));
        }
        worst = std::max(worst, std::abs(got - exact) / (scale + 1e-30));
      }
    }
    return {worst, padding_kept};
  }
};

using Product = void (*)(bool, bool, int64_t, int64_t, int64_t, const float*, int64_t, const float*,
                         int64_t, bool, float*, int64_t);

std::vector<float> run(Product product, const Problem& p, bool accumulate) {
  std::vector<float> c = p.c;
  product(p.trans_a, p.trans_b, p.m, p.n, p.k, p.a.data(), p.lda, p.b.data(), p.ldb, accumulate,
          c.data(), p.ldc);
  return c;
}

// Whether two vectors hold the same bits: == would take -0 for 0, and never NaN for NaN.
bool same_bits(const std::vector<float>& x, const std::vector<float>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

// Shapes of the passes (batch 256 or 512, widths 256, the critic's 17 inputs) and ragged ones
// that cut every tile and depth block.
const std::vector<std::vector<int64_t>> kShapes = {
    {256, 256, 256}, {512, 256, 17}, {256, 17, 512}, {2, 256, 512}, {37, 45, 300}, {13, 33, 19},
    {1, 17, 1},      {29, 61, 600},  {12, 32, 16},   {5, 100, 257}, {512, 2, 256}, {256, 1, 256},
    {70, 2, 600},    {1, 1, 5},      {2, 12, 40},    {9, 24, 300},  {15, 40, 20}};

void check_against_reference(Product product) {
  unsigned seed = 1;
  for (const auto& shape : kShapes) {
    for (int t = 0; t < 8; ++t) {
      for (const bool accumulate : {false, true}) {
        const Problem p(t & 1, t & 2, shape[0], shape[1], shape[2], seed++, !(t & 4));
        INFO("m " << p.m << " n " << p.n << " k " << p.k << " trans_a " << p.trans_a << " trans_b "
                  << p.trans_b << " lda " << p.lda << " ldb " << p.ldb << " accumulate "
                  << accumulate);
        const auto [worst, padding_kept] = p.error(run(product, p, accumulate), accumulate);
        CHECK(worst < 2e-6);
        CHECK(padding_kept);
      }
    }
  }
}

}  // namespace

TEST_CASE("dense::gemm computes op(a) op(b) for every transpose, edge and depth") {
  INFO("kernel " << gemm_kernel_name());
  check_against_reference(&gemm);
}

namespace {

using NarrowProduct = void (*)(bool, bool, int64_t, int64_t, int64_t, const float*, int64_t,
                               const float*, int64_t, bool, float*, int64_t, bool);

// A hand-written kernel: its wide product and its narrow one, where the CPU can run them.
struct HandKernel {
  const char* name;
  bool available;
  Product wide;
  NarrowProduct narrow;
};

std::vector<HandKernel> hand_kernels() {
  std::vector<HandKernel> kernels = {
      {"AVX-512", avx512_available(), &avx512_product, &avx512_narrow_sgemm},
      {"AVX2", avx2_available(), &avx2_product, &avx2_narrow_sgemm}};
  for (const HandKernel& kernel : kernels) {
    if (!kernel.available)
      WARN("skipped for " << kernel.name << ": this CPU has no " << kernel.name);
  }
  return kernels;
}

// c as the kernels document their order: per element and depth block, fused multiply-adds over k
// in order from zero, then added to what c holds (c itself when accumulating).
std::vector<float> ordered_sums(const Problem& p, bool accumulate) {
  std::vector<float> c = p.c;
  for (int64_t i = 0; i < p.m; ++i) {
    for (int64_t j = 0; j < p.n; ++j) {
      float& element = c[i * p.ldc + j];
      bool add = accumulate;
      for (int64_t d0 = 0; d0 < p.k; d0 += kDepthBlock) {
        float sum = 0.0f;
        for (int64_t kk = d0; kk < std::min(p.k, d0 + kDepthBlock); ++kk) {
          const float a = p.trans_a ? p.a[kk * p.lda + i] : p.a[i * p.lda + kk];
          const float b = p.trans_b ? p.b[j * p.ldb + kk] : p.b[kk * p.ldb + j];
          sum = std::fma(a, b, sum);
        }
        element = add ? sum + element : sum;
        add = true;
      }
      if (p.k == 0 && !accumulate) element = 0.0f;
    }
  }
  return c;
}

}  // namespace

TEST_CASE("each hand-written product matches the reference and does not depend on the threads") {
  const int threads = at::get_num_threads();
  for (const HandKernel& kernel : hand_kernels()) {
    if (!kernel.available) continue;
    INFO("kernel " << kernel.name);
    check_against_reference(kernel.wide);
    // 300 columns: the AVX2 kernel's two threads split the packing of op(b)'s panels, the last
    // one partial. They are held to the documented order itself: a panel left unpacked would hold
    // an earlier product's, which a one-thread run just before could have left right. At depth
    // 17 they take the 87 row blocks of 520 rows in chunks of 21 down to 4, then the last one.
    for (int t = 0; t < 8; ++t) {
      const Problem p(t & 1, t & 2, t & 4 ? 520 : 512, 300, t & 4 ? 17 : 300, 7 + t);
      INFO("trans_a " << p.trans_a << " trans_b " << p.trans_b << " k " << p.k);
      at::set_num_threads(2);
      const std::vector<float> two = run(kernel.wide, p, true);
      at::set_num_threads(1);
      const std::vector<float> one = run(kernel.wide, p, true);
      CHECK(same_bits(two, ordered_sums(p, true)));
      CHECK(same_bits(one, two));
      CHECK(one != p.c);
    }
  }
  at::set_num_threads(threads);
}

TEST_CASE("the AVX-512 and AVX2 products sum in one documented order, so they agree bit for bit") {
  for (const HandKernel& kernel : hand_kernels()) {
    if (!kernel.available) continue;
    unsigned seed = 200;
    for (const auto& shape : kShapes) {
      for (int t = 0; t < 4; ++t) {
        for (const bool accumulate : {false, true}) {
          const Problem p(t & 1, t & 2, shape[0], shape[1], shape[2], seed++);
          INFO("kernel " << kernel.name << " m " << p.m << " n " << p.n << " k " << p.k
                         << " trans_a " << p.trans_a << " trans_b " << p.trans_b << " accumulate "
                         << accumulate);
          CHECK(same_bits(run(kernel.wide, p, accumulate), ordered_sums(p, accumulate)));
        }
      }
    }
  }
}

TEST_CASE("each narrow product sums as its wide product, bit for bit, also as a transpose") {
  // m x n x k with n <= 2, computed directly, and with m and n swapped, as its transpose.
  const std::vector<std::vector<int64_t>> shapes = {{512, 2, 256}, {256, 1, 256}, {70, 2, 600},
                                                    {1, 2, 17},    {65, 1, 64},   {3, 2, 257}};
  for (const HandKernel& kernel : hand_kernels()) {
    if (!kernel.available) continue;
    unsigned seed = 100;
    for (const auto& shape : shapes) {
      for (int t = 0; t < 4; ++t) {
        for (const bool accumulate : {false, true}) {
          const bool ta = t & 1, tb = t & 2;
          INFO("kernel " << kernel.name << " m " << shape[0] << " n " << shape[1] << " k "
                         << shape[2] << " trans_a " << ta << " trans_b " << tb << " accumulate "
                         << accumulate);
          const Problem direct(ta, tb, shape[0], shape[1], shape[2], seed++);
          std::vector<float> narrow = direct.c;
          kernel.narrow(ta, tb, direct.m, direct.n, direct.k, direct.a.data(), direct.lda,
                        direct.b.data(), direct.ldb, accumulate, narrow.data(), direct.ldc, false);
          CHECK(same_bits(narrow, run(kernel.wide, direct, accumulate)));
          // c[n, m] = op(a) op(b) computed as cᵀ = op(b)ᵀ op(a)ᵀ.
          const Problem wide(ta, tb, shape[1], shape[0], shape[2], seed++);
          std::vector<float> transposed = wide.c;
          kernel.narrow(!tb, !ta, wide.n, wide.m, wide.k, wide.b.data(), wide.ldb, wide.a.data(),
                        wide.lda, accumulate, transposed.data(), wide.ldc, true);
          CHECK(same_bits(transposed, run(kernel.wide, wide, accumulate)));
        }
      }
    }
  }
}

TEST_CASE("an empty depth writes zeros, or leaves c alone when accumulating") {
  std::vector<Product> products = {&gemm};
  for (const HandKernel& kernel : hand_kernels()) {
    if (kernel.available) products.push_back(kernel.wide);
  }
  for (const Product product : products) {
    for (const int64_t n : {40, 2}) {  // gemm() sends 2 columns to the narrow kernel
      INFO("n " << n);
      Problem p(false, false, 20, n, 0, 3);
      const std::vector<float> kept = run(product, p, true);
      CHECK(kept == p.c);
      const std::vector<float> zeroed = run(product, p, false);
      CHECK(zeroed[0] == 0.0f);
      CHECK(zeroed[19 * p.ldc + n - 1] == 0.0f);
      CHECK(zeroed[19 * p.ldc + n] == p.c[19 * p.ldc + n]);  // padding
    }
  }
}

namespace {

std::vector<float> normal_values(size_t count, unsigned seed) {
  std::mt19937 engine(seed);
  std::normal_distribution<float> normal;
  std::vector<float> v(count);
  for (float& x : v) x = normal(engine);
  return v;
}

// The element-wise steps the epilogues fuse, as plain scalar loops.
float activate(float z, Activation activation) {
  const float slope = static_cast<float>(guidedrl::kLeakyReluSlope);
  switch (activation) {
    case Activation::kLeakyRelu:
      return std::max(z, 0.0f) + slope * std::min(z, 0.0f);
    case Activation::kRelu:
      return z > 0.0f ? z : 0.0f;
    case Activation::kTanh:
      return std::tanh(z);
  }
  return z;
}

float derivative(float g, float y, Activation activation) {
  const float slope = static_cast<float>(guidedrl::kLeakyReluSlope);
  switch (activation) {
    case Activation::kLeakyRelu:
      return g * (y > 0.0f ? 1.0f : slope);
    case Activation::kRelu:
      return y > 0.0f ? g : 0.0f;
    case Activation::kTanh:
      return g * (1.0f - y * y);
  }
  return g;
}

}  // namespace

TEST_CASE("a layer's fused bias, activation and activation derivative equal the separate loops") {
  INFO("kernel " << gemm_kernel_name());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int64_t rows = 37;
  // 300 inputs: two depth blocks, so the epilogue also follows an accumulated block. 45, 40 and
  // 20 columns end on tiles more than half a vector wide, exactly one, and less.
  for (const auto& [in, out] :
       std::vector<std::pair<int64_t, int64_t>>{{300, 45}, {24, 40}, {40, 20}}) {
    INFO("in " << in << " out " << out);
    std::vector<float> x = normal_values(rows * in, 1), w = normal_values(out * in, 2);
    const std::vector<float> b = normal_values(out, 3);
    std::vector<float> g = normal_values(rows * out, 4);
    // A NaN in the input's first row and in the gradient, where the selects' operand orders show,
    // and a signed zero, which == would not tell from 0.
    x[0] = nan;
    x[in + 1] = -0.0f;
    g[out + 2] = nan;
    for (const Activation activation :
         {Activation::kLeakyRelu, Activation::kRelu, Activation::kTanh}) {
      INFO("activation " << static_cast<int>(activation));
      for (const bool activated : {true, false}) {
        std::vector<float> fused(rows * out), separate(rows * out);
        linear_forward(x.data(), rows, in, w.data(), b.data(), out, activated, activation,
                       fused.data());
        gemm(false, true, rows, out, in, x.data(), in, w.data(), in, false, separate.data(), out);
        for (int64_t i = 0; i < rows * out; ++i) {
          const float z = separate[i] + b[i % out];
          separate[i] = activated ? activate(z, activation) : z;
        }
        CHECK(same_bits(fused, separate));
      }
      // The gradient into the input of a layer fed by activated y [rows, in].
      std::vector<float> y(rows * in);
      for (int64_t i = 0; i < rows * in; ++i) y[i] = activate(x[i], activation);
      std::vector<float> fused(rows * in), separate(rows * in);
      input_gradient_through_activation(g.data(), rows, out, w.data(), in, y.data(), activation,
                                        fused.data());
      input_gradient(g.data(), rows, out, w.data(), in, 0, in, separate.data());
      for (int64_t i = 0; i < rows * in; ++i)
        separate[i] = derivative(separate[i], y[i], activation);
      CHECK(same_bits(fused, separate));
      const auto zeros = std::count(fused.begin(), fused.end(), 0.0f);
      if (activation == Activation::kRelu) CHECK(zeros > rows * in / 4);  // the mask did apply
    }
  }
}

TEST_CASE("a layer without inputs is its activated bias") {
  if (std::string(gemm_kernel_name()) == "openblas") {
    WARN("skipped: BLAS refuses a product without depth (dense::gemm uses OpenBLAS here)");
    return;
  }
  const int64_t rows = 7, out = 40;
  const std::vector<float> b = normal_values(out, 5);
  std::vector<float> y(rows * out, 9.0f);
  linear_forward(nullptr, rows, 0, nullptr, b.data(), out, true, Activation::kLeakyRelu, y.data());
  for (int64_t i = 0; i < rows * out; ++i) {
    INFO("element " << i);
    CHECK(y[i] == activate(b[i % out], Activation::kLeakyRelu));
  }
}

TEST_CASE("row sums of squares equal the sequential scalar sums bit for bit") {
  for (const auto& [rows, width] : std::vector<std::pair<int64_t, int64_t>>{
           {256, 256}, {37, 45}, {16, 16}, {5, 300}, {33, 7}}) {
    INFO("rows " << rows << " width " << width);
    const std::vector<float> h = normal_values(rows * width, 9);
    std::vector<float> sums(rows), expected(rows);
    row_sums_of_squares(h.data(), rows, width, sums.data());
    for (int64_t i = 0; i < rows; ++i) {
      float sum = 0.0f;
      for (int64_t j = 0; j < width; ++j) sum += h[i * width + j] * h[i * width + j];
      expected[i] = sum;
    }
    CHECK(sums == expected);
  }
}

TEST_CASE("a bias gradient equals the sequential column sums bit for bit, whatever db held") {
  for (const auto& [rows, width] : std::vector<std::pair<int64_t, int64_t>>{
           {512, 256}, {256, 17}, {37, 300}, {1, 2}, {3, 129}}) {
    INFO("rows " << rows << " width " << width);
    const std::vector<float> g = normal_values(rows * width, 11);
    std::vector<float> db(width, 7.0f), expected(width, 0.0f);
    bias_gradient(g.data(), rows, width, db.data());
    for (int64_t i = 0; i < rows; ++i) {
      for (int64_t j = 0; j < width; ++j) expected[j] += g[i * width + j];
    }
    CHECK(db == expected);
  }
}
