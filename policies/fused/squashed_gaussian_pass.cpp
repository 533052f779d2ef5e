#include "policies/fused/squashed_gaussian_pass.h"

#include <cmath>
#include <stdexcept>

namespace guidedrl {

namespace {

// torch.nn.functional.softplus with its threshold 20, and its derivative.
float softplus(float x) { return x > 20.0f ? x : std::log1p(std::exp(x)); }
float softplus_derivative(float x) { return x > 20.0f ? 1.0f : 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

SquashedGaussianPass::SquashedGaussianPass(int64_t action_dim,
                                           const SquashedGaussianOptions& options, int64_t max_rows)
    : action_dim_(action_dim),
      log_std_min_(static_cast<float>(options.log_std_min)),
      log_std_max_(static_cast<float>(options.log_std_max)),
      u_(static_cast<size_t>(max_rows * action_dim)),
      log_std_(u_.size()),
      action_(u_.size()),
      log_prob_(static_cast<size_t>(max_rows)) {}

void SquashedGaussianPass::sample(const float* heads, const float* noise, int64_t rows) {
  if (rows * action_dim_ > static_cast<int64_t>(u_.size())) {
    throw std::logic_error("SquashedGaussianPass: more rows than allocated");
  }
  heads_ = heads;
  noise_ = noise;
  rows_ = rows;
  const float half_log_two_pi = static_cast<float>(0.5 * std::log(2.0 * M_PI));
  const float log_two = static_cast<float>(std::log(2.0));
  const int64_t A = action_dim_;
  for (int64_t i = 0; i < rows; ++i) {
    float sum = 0.0f;
    for (int64_t j = 0; j < A; ++j) {
      const int64_t k = i * A + j;
      const float mean = heads[i * 2 * A + j];
      const float log_std =
          std::fmin(std::fmax(heads[i * 2 * A + A + j], log_std_min_), log_std_max_);
      const float u = mean + std::exp(log_std) * noise[k];
      const float z = (u - mean) * std::exp(-log_std);
      const float tanh_log_det = 2.0f * (log_two - u - softplus(-2.0f * u));
      sum += -0.5f * z * z - log_std - half_log_two_pi - tanh_log_det;
      u_[k] = u;
      log_std_[k] = log_std;
      action_[k] = std::tanh(u);
    }
    log_prob_[i] = sum;
  }
}

void SquashedGaussianPass::backward(const float* d_action, const float* d_log_prob,
                                    float* d_heads) const {
  const int64_t A = action_dim_;
  for (int64_t i = 0; i < rows_; ++i) {
    const float g_log_prob = d_log_prob[i];
    for (int64_t j = 0; j < A; ++j) {
      const int64_t k = i * A + j;
      const float u = u_[k], log_std = log_std_[k], a = action_[k];
      const float std = std::exp(log_std), inverse_std = std::exp(-log_std);
      const float mean = heads_[i * 2 * A + j];
      const float z = (u - mean) * inverse_std;
      // log π = Σ -z²/2 - log σ - log √(2π) - 2 (log 2 - u - softplus(-2u)), z = (u - μ)/σ.
      const float d_tanh_log_det = 2.0f * (2.0f * softplus_derivative(-2.0f * u) - 1.0f);
      const float d_u =
          d_action[k] * (1.0f - a * a) + g_log_prob * (-z * inverse_std - d_tanh_log_det);
      const float raw_log_std = heads_[i * 2 * A + A + j];
      const bool inside = raw_log_std >= log_std_min_ && raw_log_std <= log_std_max_;
      d_heads[i * 2 * A + j] = d_u + g_log_prob * z * inverse_std;
      d_heads[i * 2 * A + A + j] =
          inside ? d_u * std * noise_[k] + g_log_prob * (z * z - 1.0f) : 0.0f;
    }
  }
}

}  // namespace guidedrl
