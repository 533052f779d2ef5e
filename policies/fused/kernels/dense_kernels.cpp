#include "policies/fused/kernels/dense_kernels.h"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "policies/fused/kernels/avx2_gemm.h"
#include "policies/fused/kernels/avx2_narrow_gemm.h"
#include "policies/fused/kernels/avx2_rows.h"
#include "policies/fused/kernels/avx512_gemm.h"
#include "policies/fused/kernels/avx512_narrow_gemm.h"
#include "policies/fused/kernels/avx512_rows.h"

namespace guidedrl::dense {

namespace {

enum class Kernel { kAvx512, kAvx2, kBlas };

Kernel kernel() {
  static const Kernel chosen = [] {
    const char* value = std::getenv("GUIDEDRL_GEMM");
    const std::string request = value == nullptr ? "auto" : value;
    if (request == "blas") return Kernel::kBlas;
    if (request == "avx2") {
      if (!avx2_available()) {
        throw InputError(
            "environment variable GUIDEDRL_GEMM=\"avx2\": this CPU lacks AVX2 or FMA; "
            "accepted here are \"auto\" and \"blas\"");
      }
      return Kernel::kAvx2;
    }
    if (request != "auto") {
      throw InputError("environment variable GUIDEDRL_GEMM=\"" + request +
                       "\": accepted are \"auto\" (AVX-512, else AVX2, where the CPU has it), "
                       "\"avx2\" and \"blas\"");
    }
    return avx512_available() ? Kernel::kAvx512 : avx2_available() ? Kernel::kAvx2 : Kernel::kBlas;
  }();
  return chosen;
}

using Product = void (*)(bool, bool, int64_t, int64_t, int64_t, const float*, int64_t, const float*,
                         int64_t, bool, float*, int64_t, const Epilogue&);
using NarrowProduct = void (*)(bool, bool, int64_t, int64_t, int64_t, const float*, int64_t,
                               const float*, int64_t, bool, float*, int64_t, bool);

// The chosen kernel's products (null on BLAS).
Product wide_product() {
  return kernel() == Kernel::kAvx512 ? &avx512_sgemm
         : kernel() == Kernel::kAvx2 ? &avx2_sgemm
                                     : nullptr;
}
NarrowProduct narrow_product() {
  return kernel() == Kernel::kAvx512 ? &avx512_narrow_sgemm
         : kernel() == Kernel::kAvx2 ? &avx2_narrow_sgemm
                                     : nullptr;
}

}  // namespace

const char* gemm_kernel_name() {
  switch (kernel()) {
    case Kernel::kAvx512:
      return "avx512";
    case Kernel::kAvx2:
      return "avx2";
    case Kernel::kBlas:
      break;
  }
  return "openblas";
}

void gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
          const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc) {
  if (const NarrowProduct narrow = narrow_product()) {
    if (n <= kNarrowMaxWidth) {
      narrow(trans_a, trans_b, m, n, k, a, lda, b, ldb, accumulate, c, ldc, false);
      return;
    }
    if (m <= kNarrowMaxWidth) {  // as its transpose, cᵀ = op(b)ᵀ · op(a)ᵀ
      narrow(!trans_b, !trans_a, n, m, k, b, ldb, a, lda, accumulate, c, ldc, true);
      return;
    }
    if (n > 16) {
      wide_product()(trans_a, trans_b, m, n, k, a, lda, b, ldb, accumulate, c, ldc, {});
      return;
    }
  }
  cblas_sgemm(CblasRowMajor, trans_a ? CblasTrans : CblasNoTrans,
              trans_b ? CblasTrans : CblasNoTrans, m, n, k, 1.0f, a, lda, b, ldb,
              accumulate ? 1.0f : 0.0f, c, ldc);
}

// The loops below are written to vectorise (restrict pointers, selects instead of branches):
// a branch on the sign of 65 536 activations mispredicts half the time.

namespace {

void add_bias_activate(float* y, int64_t rows, int64_t out, const float* b, bool activate,
                       Activation activation) {
  const float slope = static_cast<float>(kLeakyReluSlope);
  const float* __restrict bias = b;
  for (int64_t i = 0; i < rows; ++i) {
    float* __restrict row = y + i * out;
    if (!activate) {
      for (int64_t j = 0; j < out; ++j) row[j] += bias[j];
      continue;
    }
    switch (activation) {
      case Activation::kLeakyRelu:
        for (int64_t j = 0; j < out; ++j) {
          // max(z, 0) + slope min(z, 0) is z > 0 ? z : slope z exactly, without a branch.
          const float z = row[j] + bias[j];
          row[j] = std::max(z, 0.0f) + slope * std::min(z, 0.0f);
        }
        break;
      case Activation::kRelu:
        for (int64_t j = 0; j < out; ++j) {
          const float z = row[j] + bias[j];
          row[j] = z > 0.0f ? z : 0.0f;
        }
        break;
      case Activation::kTanh:
        for (int64_t j = 0; j < out; ++j) row[j] = std::tanh(row[j] + bias[j]);
        break;
    }
  }
}

// Whether a layer's product of `n` columns may run on the wide kernel, which can fuse an epilogue
// (the layers call it directly, bypassing gemm()'s narrow routes).
bool fuses(int64_t n) { return n > 16 && wide_product() != nullptr; }

}  // namespace

void linear_forward(const float* x, int64_t rows, int64_t in, const float* w, const float* b,
                    int64_t out, bool activate, Activation activation, float* y) {
  using Kind = Epilogue::Kind;
  // An empty depth goes to the separate loops: the hand-written products write its zeros and
  // return before any epilogue.
  if (fuses(out) && in > 0 && (!activate || activation != Activation::kTanh)) {
    Epilogue e;
    e.kind = !activate                              ? Kind::kBias
             : activation == Activation::kLeakyRelu ? Kind::kBiasLeakyRelu
                                                    : Kind::kBiasRelu;
    e.bias = b;
    e.slope = static_cast<float>(kLeakyReluSlope);
    wide_product()(false, true, rows, out, in, x, in, w, in, false, y, out, e);
    return;
  }
  gemm(false, true, rows, out, in, x, in, w, in, false, y, out);
  add_bias_activate(y, rows, out, b, activate, activation);
}

void activation_backward(float* g, const float* y, int64_t rows, int64_t out, bool activate,
                         Activation activation, float* db) {
  const float slope = static_cast<float>(kLeakyReluSlope);
  for (int64_t i = 0; activate && i < rows; ++i) {
    float* __restrict grad = g + i * out;
    const float* __restrict value = y + i * out;
    // The derivative from the output: leaky ReLU keeps the sign, as torch's in-place backward.
    switch (activation) {
      case Activation::kLeakyRelu:
        for (int64_t j = 0; j < out; ++j) grad[j] *= value[j] > 0.0f ? 1.0f : slope;
        break;
      case Activation::kRelu:
        for (int64_t j = 0; j < out; ++j) grad[j] = value[j] > 0.0f ? grad[j] : 0.0f;
        break;
      case Activation::kTanh:
        for (int64_t j = 0; j < out; ++j) grad[j] *= 1.0f - value[j] * value[j];
        break;
    }
  }
  if (db != nullptr) bias_gradient(g, rows, out, db);
}

void row_sums_of_squares(const float* h, int64_t rows, int64_t width, float* out) {
  if (avx512_available()) {
    avx512_row_sums_of_squares(h, rows, width, out);
    return;
  }
  if (avx2_available()) {
    avx2_row_sums_of_squares(h, rows, width, out);
    return;
  }
  for (int64_t i = 0; i < rows; ++i) {
    float sum = 0.0f;
    for (int64_t j = 0; j < width; ++j) sum += h[i * width + j] * h[i * width + j];
    out[i] = sum;
  }
}

void bias_gradient(const float* g, int64_t rows, int64_t out, float* db) {
  std::fill_n(db, out, 0.0f);
  if (avx512_available()) {
    avx512_add_column_sums(g, rows, out, db);
    return;
  }
  for (int64_t i = 0; i < rows; ++i) {
    const float* __restrict grad = g + i * out;
    float* __restrict bias = db;
    for (int64_t j = 0; j < out; ++j) bias[j] += grad[j];
  }
}

void weight_gradient(const float* g, int64_t rows, int64_t out, const float* x, int64_t in,
                     float* dw) {
  gemm(true, false, out, in, rows, g, out, x, in, false, dw, in);
}

void input_gradient(const float* g, int64_t rows, int64_t out, const float* w, int64_t in,
                    int64_t first, int64_t count, float* dx) {
  gemm(false, false, rows, count, out, g, out, w + first, in, false, dx, count);
}

void input_gradient_through_activation(const float* g, int64_t rows, int64_t out, const float* w,
                                       int64_t in, const float* y, Activation activation,
                                       float* dx) {
  if (fuses(in) && out > 0 && activation != Activation::kTanh) {
    Epilogue e;
    e.kind = activation == Activation::kLeakyRelu ? Epilogue::Kind::kLeakyReluDerivative
                                                  : Epilogue::Kind::kReluDerivative;
    e.y = y;
    e.ldy = in;
    e.slope = static_cast<float>(kLeakyReluSlope);
    wide_product()(false, false, rows, in, out, g, out, w, in, false, dx, in, e);
    return;
  }
  input_gradient(g, rows, out, w, in, 0, in, dx);
  activation_backward(dx, y, rows, in, true, activation, nullptr);
}

}  // namespace guidedrl::dense
