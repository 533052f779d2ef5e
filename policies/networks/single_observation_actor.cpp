#include "policies/networks/single_observation_actor.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace guidedrl {

namespace {

using RowMajorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void activate_in_place(float* x, int64_t n, Activation activation) {
  switch (activation) {
    case Activation::kLeakyRelu:
      for (int64_t i = 0; i < n; ++i) x[i] = x[i] > 0.0f ? x[i] : kLeakyReluSlope * x[i];
      return;
    case Activation::kRelu:
      for (int64_t i = 0; i < n; ++i) x[i] = std::max(x[i], 0.0f);
      return;
    case Activation::kTanh:
      for (int64_t i = 0; i < n; ++i) x[i] = std::tanh(x[i]);
      return;
  }
}

}  // namespace

SingleObservationActor::SingleObservationActor(const SquashedGaussianActorImpl& actor)
    : actor_(actor) {
  int64_t widest = 0;
  for (const auto& layer : actor.network()->layers()) {
    widest = std::max(widest, layer->options.out_features());
  }
  front_.resize(widest);
  back_.resize(widest);
}

void SingleObservationActor::heads(const float* observation, float* mean, float* log_std) {
  const Mlp& network = actor_.network();
  const auto& layers = network->layers();
  const float* in = observation;
  float* out = front_.data();
  for (size_t i = 0; i < layers.size(); ++i) {
    // Parameters are read afresh each call: loading a checkpoint may replace their storage.
    const torch::Tensor& weight = layers[i]->weight;
    const int64_t rows = weight.size(0), cols = weight.size(1);
    Eigen::Map<const RowMajorMatrix> w(weight.data_ptr<float>(), rows, cols);
    Eigen::Map<const Eigen::VectorXf> b(layers[i]->bias.data_ptr<float>(), rows);
    Eigen::Map<const Eigen::VectorXf> x(in, cols);
    Eigen::Map<Eigen::VectorXf> y(out, rows);
    y.noalias() = w * x;
    y += b;
    if (i + 1 < layers.size()) activate_in_place(out, rows, network->activation());
    in = out;
    out = out == front_.data() ? back_.data() : front_.data();
  }
  const int64_t d = actor_.action_dim();
  const auto& options = actor_.options();
  for (int64_t j = 0; j < d; ++j) {
    mean[j] = in[j];
    log_std[j] = std::clamp(in[d + j], static_cast<float>(options.log_std_min),
                            static_cast<float>(options.log_std_max));
  }
}

}  // namespace guidedrl
