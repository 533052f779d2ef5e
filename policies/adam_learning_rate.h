#pragma once

#include <torch/torch.h>

namespace guidedrl {

// Sets the learning rate of every parameter group (for schedules such as linear decay).
inline void set_learning_rate(torch::optim::Adam& optimizer, double learning_rate) {
  for (auto& group : optimizer.param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
  }
}

}  // namespace guidedrl
