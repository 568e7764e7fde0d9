#include <algorithm>
#include <cmath>

#include "estimation/ema_output_error.h"
#include "estimation/pass_scalars.h"
#include "lib/numerics/runge_kutta.h"

namespace emadiag::detail {

template <class S>
void EmaOutputError::thermal_pass(const Eigen::VectorXd& q, Eigen::VectorXd& r,
                                  Eigen::MatrixXd* J) const {
  const int np = parameter_count();
  const int nd = J ? np : 1;
  const std::vector<S> pt = pass_parameters<S>(
      model_, q, free_, nd, J ? all_columns(static_cast<int>(free_.size())) : std::vector<int>{});
  std::size_t thermal_index = 0;
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    if (!s.has_thermal) continue;
    const Eigen::Index t0 = static_cast<Eigen::Index>(free_.size() + 2 * thermal_index);
    S tw = constant<S>(q[t0], nd), tn = constant<S>(q[t0 + 1], nd);
    if constexpr (!std::is_same_v<S, double>)
      if (J) tw.derivatives()[t0] = 1.0, tn.derivatives()[t0 + 1] = 1.0;
    thermal_rows<S>(s, s_index, q, pt, nd, tw, tn, r, J);
    ++thermal_index;
  }
}

// Thermal: blocks of B samples; losses averaged over each block at the measured load and speed.
template <class M>
void EmaOutputError::block_heats(const Series& s, const Eigen::VectorXd& q, bool with_jacobian,
                                 Eigen::VectorXd& heat, Eigen::MatrixXd& derivatives) const {
  const int n_main = with_jacobian ? static_cast<int>(mechanical_columns_.size()) : 0;
  const std::vector<M> pm =
      pass_parameters<M>(model_, q, free_, std::max(n_main, 1),
                         with_jacobian ? mechanical_columns_ : std::vector<int>{});
  const double ta = parameter_value(pm[kAmbientTemperature]);
  const std::size_t B = block_length(s), blocks = s.w.size() / B;
  heat.resize(static_cast<Eigen::Index>(blocks));
  derivatives.setZero(with_jacobian ? heat.size() : 0, parameter_count());
  for (std::size_t b = 0; b < blocks; ++b) {
    M sum = constant<M>(0.0, std::max(n_main, 1));
    const std::size_t end = (b + 1) * B;
    if constexpr (kIsLaneDual<M>) {
      // Four samples at a time; lanes past the block's end are masked out.
      for (std::size_t k = b * B; k < end; k += 4) {
        Lanes w = Lanes::Zero(), f = Lanes::Zero(), in_block = Lanes::Zero();
        for (std::size_t l = 0; l < 4 && k + l < end; ++l)
          w[l] = s.w[k + l], f[l] = s.f[k + l], in_block[l] = 1.0;
        const auto rr = model_.rates<M, RatesScope::kLosses>(
            pm, EmaState<M>{M(0.0), M(w), M(ta), M(ta)}, EmaInputs<Lanes>{Lanes::Zero(), f});
        sum = sum + (rr.power.screw_loss + rr.power.friction_loss) * in_block;
      }
    } else {
      // the angle from the rod, as the one-step rows take it: losses that depend on the position
      // (an unmeasured spring load, a spall) are those of each sample's place on the stroke
      const M rpr = pm[kScrewLead] / (2.0 * M_PI);
      for (std::size_t k = b * B; k < end; ++k) {
        const M theta = s.has_x ? M(s.x[k] / rpr) : M(0.0);
        const auto rr = model_.rates<M, RatesScope::kLosses>(
            pm, EmaState<M>{theta, M(s.w[k]), M(ta), M(ta)}, EmaInputs<double>{0.0, s.f[k]});
        sum += rr.power.screw_loss + rr.power.friction_loss;
      }
    }
    const Eigen::Index row = static_cast<Eigen::Index>(b);
    heat[row] = total_value(sum) / static_cast<double>(B);
    if constexpr (!std::is_same_v<M, double>)
      for (int d = 0; d < n_main; ++d)
        derivatives(row, mechanical_columns_[static_cast<std::size_t>(d)]) =
            total_derivative(sum, d) / static_cast<double>(B);
  }
}

template <class S>
void EmaOutputError::thermal_rows(const Series& s, std::size_t s_index, const Eigen::VectorXd& q,
                                  const std::vector<S>& pt, int nd, S tw, S tn, Eigen::VectorXd& r,
                                  Eigen::MatrixXd* J) const {
  const int np = parameter_count();
  int row = thermal_row_[s_index];
  const std::size_t B = block_length(s), blocks = s.w.size() / B;
  const double step = static_cast<double>(B) * s.h;
  // The heat depends on the mechanical parameters only: computed with their directions alone.
  Eigen::VectorXd heats;
  Eigen::MatrixXd heat_derivatives;
  const int n_main = J ? static_cast<int>(mechanical_columns_.size()) : 0;
  if (in_lanes(n_main))
    with_lane_width(n_main, [&](auto width) {
      block_heats<LaneDual<decltype(width)::value>>(s, q, J != nullptr, heats, heat_derivatives);
      return true;
    });
  else
    with_directions(n_main, [&](auto scalar) {
      block_heats<decltype(scalar)>(s, q, J != nullptr, heats, heat_derivatives);
    });
  for (std::size_t b = 0; b < blocks; ++b) {
    S heat = constant<S>(heats[static_cast<Eigen::Index>(b)], nd);
    if constexpr (!std::is_same_v<S, double>)
      if (J) heat.derivatives().head(np) = heat_derivatives.row(static_cast<Eigen::Index>(b));
    const double i_rms = blocks_[s_index].i_rms[b];
    const auto f = [&](double, const StatePair<S>& x) {
      const auto rr = model_.rates<S>(pt, EmaState<S>{S(0.0), S(0.0), x.first, x.second},
                                      EmaInputs<double>{i_rms, 0.0});
      return StatePair<S>{rr.derivative.winding_temperature,
                          rr.derivative.nut_temperature + heat / pt[kNutHeatCapacity]};
    };
    const StatePair<S> x1 = rk4_step(f, 0.0, StatePair<S>{tw, tn}, step);
    const S &tw1 = x1.first, &tn1 = x1.second;
    // The block's mean reading against the model's mean over the block (trapezoid).
    const double scale = std::sqrt(static_cast<double>(B));
    const S ew = (0.5 * (tw + tw1) - blocks_[s_index].tw[b]) * (scale / sigma_tw_[s_index]);
    const S en = (0.5 * (tn + tn1) - blocks_[s_index].tn[b]) * (scale / sigma_tn_[s_index]);
    r[row] = value_of(ew);
    r[row + 1] = value_of(en);
    if constexpr (!std::is_same_v<S, double>)
      if (J) {
        J->row(row) = ew.derivatives().head(np).transpose();
        J->row(row + 1) = en.derivatives().head(np).transpose();
      }
    row += 2;
    tw = tw1;
    tn = tn1;
  }
}

// evaluate (ema_output_error.cpp) dispatches to these (with_directions).
template void EmaOutputError::thermal_pass<double>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                   Eigen::MatrixXd*) const;
template void EmaOutputError::thermal_pass<Dual8>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                  Eigen::MatrixXd*) const;
template void EmaOutputError::thermal_pass<Dual16>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                   Eigen::MatrixXd*) const;
template void EmaOutputError::thermal_pass<Dual>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                 Eigen::MatrixXd*) const;

}  // namespace emadiag::detail
