#include <cmath>
#include <optional>

#include "estimation/ema_output_error.h"
#include "estimation/pass_scalars.h"

namespace emadiag::detail {

// Bias compensation of the one-step speed rows for the noise of the measured inputs (errors in
// variables). Each predicted speed reads the measured current and load, whose noise (sigma_i,
// sigma_F, white) enters it as h rho (g_i n_i + g_F n_F) with the shaft's input gains g =
// d omega'/d input (EmaModel::input_gains): E|r|^2 grows with the gains, and plain least squares
// shrinks them (regression dilution; on sine-constant-high the inertia came out 4-6 % high at
// every rate from 2 to 10 kHz). Subtracting that expectation,
//   g(p) = -1/2 sum_k (h rho / sigma_e)^2 (sigma_i^2 g_i^2 + sigma_F^2 g_F^2)   at each step start,
// gives the cost the expectation it has with noise-free inputs (bias-compensated least squares:
// T. Söderström, "Errors-in-variables methods in system identification", Automatica 43, 2007).
// rho^2 = 340/576: RK4's weights (1, 4, 1)/6 on the step's start, middle and end, with the
// Catmull-Rom middle (-1, 9, 9, -1)/16, weigh samples k-1 .. k+2 by (-1, 13, 13, -1)/24. The
// speed reading that starts the step is not compensated: its gain is 1 - h (b + ...)/J, whose
// effect on the friction is below its standard error here.
// Its Gauss-Newton Hessian: -sum_k a_k (sigma_i^2 dg_i dg_i' + sigma_F^2 dg_F dg_F'), without
// which the refits after leaving rows out crept to the optimum by a factor 0.55 per iteration.
double EmaOutputError::cost_term(const Eigen::VectorXd& q, Eigen::VectorXd* gradient,
                                 Eigen::MatrixXd* hessian) const {
  if (!options_.compensate_input_noise) return LeastSquaresProblem::cost_term(q, gradient, hessian);
  const int n_main = gradient ? static_cast<int>(mechanical_columns_.size()) : 0;
  return with_directions(n_main, [&](auto scalar) {
    return input_noise_term<decltype(scalar)>(q, gradient, hessian);
  });
}

template <class S>
std::pair<S, Eigen::MatrixXd> EmaOutputError::input_gain_sums(std::size_t s_index,
                                                              const std::vector<S>& pm,
                                                              int n_main) const {
  const Series& s = data_[s_index];
  const S ta = pm[kAmbientTemperature];
  const S rpr = pm[kScrewLead] / (2.0 * M_PI);
  const int rows_per_step = s.has_x ? 2 : 1;
  const double vi = s.sigma_i * s.sigma_i, vf = s.sigma_f * s.sigma_f;
  S sum = constant<S>(0.0, n_main);
  Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(n_main, n_main);
  const auto add = [&](const EmaInputs<S>& g, double count) {
    sum += count * (vi * g.current * g.current + vf * g.load_force * g.load_force);
    if constexpr (!std::is_same_v<S, double>) {
      const auto di = g.current.derivatives().head(n_main);
      const auto df = g.load_force.derivatives().head(n_main);
      outer.noalias() += count * (vi * di * di.transpose() + vf * df * df.transpose());
    }
  };
  // The base model's gains are the same at every step outside the power-flow blend (K_t / J,
  // and lead / (eta J) driving or lead eta / J back-driven): those steps are counted and their
  // gains evaluated once, at the first of each side; only the few steps inside the blend are
  // evaluated one by one.
  const auto gains_at = [&](std::size_t k) {
    const EmaState<S> x{(s.has_x ? s.x[k] : 0.0) / rpr, constant<S>(s.w[k], n_main), ta, ta};
    return model_.input_gains<S>(pm, x, EmaInputs<double>{s.i[k], s.f[k]});
  };
  std::optional<std::size_t> first_driving, first_driven;
  double driving = 0.0, driven = 0.0;
  auto excluded =
      std::lower_bound(excluded_rows_.begin(), excluded_rows_.end(), mechanical_row_[s_index]);
  for (std::size_t j = 0; j < segment_count(s); ++j) {
    const int row = mechanical_row_[s_index] + static_cast<int>(j) * rows_per_step;
    while (excluded != excluded_rows_.end() && *excluded < row) ++excluded;
    if (excluded != excluded_rows_.end() && *excluded == row) continue;
    const std::size_t k = 2 * j;
    if (effects_free_) {
      // The same test as EmaModel::input_gains (power_flow, one order of operations).
      const double flow = power_flow(value_of(rpr), s.f[k], s.w[k]);
      if (std::abs(flow) > kPowerFlowSaturated) {
        std::optional<std::size_t>& first = flow > 0.0 ? first_driving : first_driven;
        if (!first) first = k;
        (flow > 0.0 ? driving : driven) += 1.0;
        continue;
      }
    }
    add(gains_at(k), 1.0);
  }
  if (first_driving) add(gains_at(*first_driving), driving);
  if (first_driven) add(gains_at(*first_driven), driven);
  return {sum, outer};
}

template <class S>
double EmaOutputError::input_noise_term(const Eigen::VectorXd& q, Eigen::VectorXd* gradient,
                                        Eigen::MatrixXd* hessian) const {
  constexpr double kRho2 = 340.0 / 576.0;
  const int n_main = gradient ? static_cast<int>(mechanical_columns_.size()) : 0;
  const std::vector<S> pm = pass_parameters<S>(model_, q, free_, n_main,
                                               gradient ? mechanical_columns_ : std::vector<int>{});
  S total = constant<S>(0.0, n_main);
  Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(n_main, n_main);
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    if (segment_length(s) != 2) continue;
    const double a = -0.5 * kRho2 * std::pow(s.h / sigma_w_[s_index], 2);
    const auto [sum, recording_outer] = input_gain_sums<S>(s_index, pm, n_main);
    total += a * sum;
    outer += (2.0 * a) * recording_outer;
  }
  if (gradient) gradient->setZero(parameter_count());
  if (hessian) hessian->setZero(parameter_count(), parameter_count());
  if constexpr (!std::is_same_v<S, double>) {
    for (int d = 0; d < n_main; ++d) {
      const int c = mechanical_columns_[static_cast<std::size_t>(d)];
      (*gradient)[c] = total.derivatives()[d];
      if (hessian)
        for (int e = 0; e < n_main; ++e)
          (*hessian)(c, mechanical_columns_[static_cast<std::size_t>(e)]) = outer(d, e);
    }
  }
  return value_of(total);
}

}  // namespace emadiag::detail
