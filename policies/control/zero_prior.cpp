// The zero prior: no guidance. With it an env behaves as the uncontrolled plant plus the RL part.
#include "core/prior.h"

namespace guidedrl {

namespace {

class ZeroPrior : public Prior {
 public:
  ZeroPrior(int state_dim, int force_dim) : state_dim_(state_dim), force_dim_(force_dim) {}
  void act(const double*, double* force) const override {
    for (int i = 0; i < force_dim_; ++i) force[i] = 0.0;
  }
  double alpha() const override { return 0.0; }
  bool is_zero() const override { return true; }
  std::vector<double> linear_gain() const override {
    return std::vector<double>(static_cast<size_t>(force_dim_ * state_dim_), 0.0);
  }

 private:
  int state_dim_;
  int force_dim_;
};

std::unique_ptr<Prior> create(ConfigReader& block, const PriorContext& context) {
  // α is accepted (and ignored) so that a sweep over α can include the zero prior.
  block.number("alpha", 0.0, Range::non_negative());
  return std::make_unique<ZeroPrior>(context.state_dim, context.force_dim);
}

}  // namespace

GUIDEDRL_REGISTER(PriorRegistry, "zero", create);

}  // namespace guidedrl
