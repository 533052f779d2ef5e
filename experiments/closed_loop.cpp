#include "experiments/closed_loop.h"

#include <Eigen/Dense>

#include "core/row_major.h"
#include "policies/control/lqr_prior.h"
#include "policies/control/riccati.h"

namespace guidedrl {

Json true_closed_loop(const Env& env, const Prior& prior) {
  const std::optional<LinearModel> model = env.linearization();
  const std::vector<double> gain = prior.linear_gain();
  if (!model || gain.size() != static_cast<size_t>(model->force_dim * model->state_dim)) {
    return nullptr;
  }
  const Eigen::MatrixXd A = from_row_major(model->A, model->state_dim, model->state_dim);
  const Eigen::MatrixXd B = from_row_major(model->B, model->state_dim, model->force_dim);
  const Eigen::MatrixXd K = from_row_major(gain, model->force_dim, model->state_dim);
  const DiscreteTimeModel sampled = ZeroOrderHoldDiscretisation(A, B, model->control_period);
  const Eigen::VectorXcd eigenvalues = sorted_eigenvalues(sampled.A - sampled.B * K);
  const double radius = eigenvalues.cwiseAbs().maxCoeff();
  return {{"eigenvalues", eigenvalues_json(eigenvalues)},
          {"spectral_radius", radius},
          {"stable", radius < 1.0}};
}

}  // namespace guidedrl
