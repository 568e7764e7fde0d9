#include "observers/ema_linearization.h"

#include <vector>

namespace emadiag {

EmaLinearModel linearize(const EmaModel& model, const EmaState<double>& x,
                         const EmaInputs<double>& u) {
  constexpr int kVars = 6;
  auto seed = [](double v, int k) { return Dual(v, DualVector::Unit(kVars, k)); };
  const EmaState<Dual> xd{seed(x.theta, 0), seed(x.omega, 1), seed(x.winding_temperature, 2),
                          seed(x.nut_temperature, 3)};
  const EmaInputs<Dual> ud{seed(u.current, 4), seed(u.load_force, 5)};
  std::vector<Dual> p;
  for (double v : model.parameters().values()) p.emplace_back(v, DualVector::Zero(kVars));
  const EmaRates<Dual> r = model.rates<Dual>(std::span<const Dual>(p), xd, ud);
  const Dual* rows[4] = {&r.derivative.theta, &r.derivative.omega,
                         &r.derivative.winding_temperature, &r.derivative.nut_temperature};
  EmaLinearModel lin;
  for (int i = 0; i < 4; ++i) {
    const DualVector& g = rows[i]->derivatives();
    lin.A.row(i) = g.head<4>().transpose();
    lin.B.row(i) = g.tail<2>().transpose();
  }
  lin.C = Eigen::Matrix4d::Identity();
  lin.C(0, 0) = model.rod_per_radian();
  lin.D.setZero();
  return lin;
}

Eigen::Vector4d ema_derivative(const EmaModel& model, const EmaState<double>& x,
                               const EmaInputs<double>& u) {
  const auto r = model.rates(x, u);
  return {r.derivative.theta, r.derivative.omega, r.derivative.winding_temperature,
          r.derivative.nut_temperature};
}

}  // namespace emadiag
