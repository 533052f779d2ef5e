#include "policies/fused/mlp_pass.h"

#include <algorithm>
#include <stdexcept>

#include "policies/fused/kernels/dense_kernels.h"

namespace guidedrl {

MlpPass::MlpPass(MlpImpl& network, int64_t max_rows) : network_(network), max_rows_(max_rows) {
  widths_.push_back(network.input_dim());
  int64_t widest = 0;
  for (const auto& layer : network.layers()) {
    widths_.push_back(layer->options.out_features());
    widest = std::max(widest, widths_.back());
    outputs_.emplace_back(static_cast<size_t>(max_rows * widths_.back()));
  }
  gradient_.resize(static_cast<size_t>(max_rows * widest));
  next_gradient_.resize(gradient_.size());
}

bool MlpPass::activated(size_t layer) const {
  return !network_.has_output_layer() || layer + 1 < network_.layers().size();
}

const float* MlpPass::forward(const float* x, int64_t rows) {
  if (rows > max_rows_) throw std::logic_error("MlpPass: more rows than allocated");
  input_ = x;
  rows_ = rows;
  const auto& layers = network_.layers();
  for (size_t l = 0; l < layers.size(); ++l) {
    float* y = outputs_[l].data();
    dense::linear_forward(x, rows, widths_[l], layers[l]->weight.data_ptr<float>(),
                          layers[l]->bias.data_ptr<float>(), widths_[l + 1], activated(l),
                          network_.activation(), y);
    x = y;
  }
  return x;
}

void MlpPass::backward(float* d_output, bool weight_gradients, float* d_input, int64_t first_input,
                       int64_t input_count) {
  const auto& layers = network_.layers();
  float* g = d_output;
  for (size_t l = layers.size(); l-- > 0;) {
    const int64_t in = widths_[l], out = widths_[l + 1];
    float* db = weight_gradients ? layers[l]->bias.mutable_grad().data_ptr<float>() : nullptr;
    // Below the top layer, g already carries this layer's activation derivative: the input
    // gradient of the layer above applied it.
    if (l + 1 == layers.size()) {
      dense::activation_backward(g, outputs_[l].data(), rows_, out, activated(l),
                                 network_.activation(), db);
    } else if (db != nullptr) {
      dense::bias_gradient(g, rows_, out, db);
    }
    const float* x = l == 0 ? input_ : outputs_[l - 1].data();
    if (weight_gradients) {
      dense::weight_gradient(g, rows_, out, x, in,
                             layers[l]->weight.mutable_grad().data_ptr<float>());
    }
    const float* w = layers[l]->weight.data_ptr<float>();
    if (l == 0) {
      if (d_input != nullptr) {
        dense::input_gradient(g, rows_, out, w, in, first_input, input_count, d_input);
      }
      break;
    }
    float* next = g == gradient_.data() ? next_gradient_.data() : gradient_.data();
    if (activated(l - 1)) {
      dense::input_gradient_through_activation(g, rows_, out, w, in, outputs_[l - 1].data(),
                                               network_.activation(), next);
    } else {
      dense::input_gradient(g, rows_, out, w, in, 0, in, next);
    }
    g = next;
  }
}

}  // namespace guidedrl
