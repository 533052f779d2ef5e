#include "policies/fused/flat_parameters.h"

namespace guidedrl {

FlatParameters::FlatParameters(torch::nn::Module& module) : parameters_(module.parameters()) {
  int64_t total = 0;
  for (const auto& p : parameters_) total += p.numel();
  values_ = torch::empty({total});
  gradients_ = torch::zeros({total});
  bind();
}

bool FlatParameters::bound() const {
  const float* base = values_.data_ptr<float>();
  int64_t offset = 0;
  for (const auto& p : parameters_) {
    if (p.data_ptr<float>() != base + offset) return false;
    if (p.requires_grad() && (!p.grad().defined() || p.grad().data_ptr<float>() !=
                                                         gradients_.data_ptr<float>() + offset)) {
      return false;
    }
    offset += p.numel();
  }
  return true;
}

void FlatParameters::bind() {
  if (bound()) return;
  torch::NoGradGuard no_grad;
  int64_t offset = 0;
  for (auto& p : parameters_) {
    const int64_t n = p.numel();
    torch::Tensor value = values_.narrow(0, offset, n).view(p.sizes());
    value.copy_(p);
    p.set_data(value);
    // Autograd accumulates into a defined gradient in place, so backward() writes the buffer.
    p.mutable_grad() = gradients_.narrow(0, offset, n).view(p.sizes());
    offset += n;
  }
}

}  // namespace guidedrl
