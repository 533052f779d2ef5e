#include "experiments/closed_loop.h"

#include <Eigen/Dense>

#include "policies/control/lqr_prior.h"
#include "policies/control/riccati.h"

namespace guidedrl {

Json true_closed_loop(const Env& env, const Prior& prior) {
  const std::optional<LinearModel> model = env.linearization();
  const std::vector<double> gain = prior.linear_gain();
  if (!model || gain.size() != static_cast<size_t>(model->force_dim * model->state_dim)) {
    return nullptr;
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::MatrixXd A =
      Eigen::Map<const RowMajor>(model->A.data(), model->state_dim, model->state_dim);
  const Eigen::MatrixXd B =
      Eigen::Map<const RowMajor>(model->B.data(), model->state_dim, model->force_dim);
  const Eigen::MatrixXd K =
      Eigen::Map<const RowMajor>(gain.data(), model->force_dim, model->state_dim);
  const DiscreteTimeModel sampled = ZeroOrderHoldDiscretisation(A, B, model->control_period);
  const Eigen::VectorXcd eigenvalues = sorted_eigenvalues(sampled.A - sampled.B * K);
  const double radius = eigenvalues.cwiseAbs().maxCoeff();
  return {{"eigenvalues", eigenvalues_json(eigenvalues)},
          {"spectral_radius", radius},
          {"stable", radius < 1.0}};
}

}  // namespace guidedrl
