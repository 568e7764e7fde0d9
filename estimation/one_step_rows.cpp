#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>

#include "estimation/ema_output_error.h"
#include "estimation/pass_scalars.h"

namespace emadiag::detail {

template <class S>
bool EmaOutputError::mechanical_pass(const Eigen::VectorXd& q, Eigen::VectorXd& r,
                                     Eigen::MatrixXd* J, bool projected) const {
  // Directions: the free parameters the mechanics depend on (only with a Jacobian), then the two
  // per-segment nuisances (initial angle and speed corrections).
  const int n_main = J ? static_cast<int>(mechanical_columns_.size()) : 0;
  const int nd = n_main + (projected ? 2 : 0);
  if (nd > kMaxDualDirections)
    throw InputError(fmt::format("identification: {} free parameters exceed {}", n_main,
                                 kMaxDualDirections - 2));
  const std::vector<S> pm =
      pass_parameters<S>(model_, q, free_, nd, J ? mechanical_columns_ : std::vector<int>{});
  const double ta = value_of(pm[kAmbientTemperature]);
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    // One-step rows of the base model go four at a time; what is left (fewer than four segments,
    // effects in the model, projected segments) goes one by one.
    std::size_t done = 0;
    if (in_lanes(n_main) && !projected && segment_length(s) == 2) {
      const bool ok = with_lane_width(n_main, [&](auto width) {
        return mechanical_rows_in_lanes<decltype(width)::value>(s, s_index, q, r, J, done);
      });
      if (!ok) return false;
    }
    if (!mechanical_rows<S>(s, s_index, pm, ta, n_main, nd, projected, done, r, J)) return false;
  }
  return true;
}

template <class S, class In>
void EmaOutputError::shaft_step(const std::vector<S>& pm, double ta, const StepInputs<In>& u,
                                double h, S& theta, S& omega) const {
  // RK4 as rk4_step (lib/numerics/runge_kutta.h) computes it, written out: the stage states built
  // in place, because on this hot path copies of Duals cost as much as their arithmetic (through
  // rk4_step's temporaries the 60 s base-model fit took 40 % longer).
  auto f = [&](const EmaState<S>& x, const In& i, const In& force, S& d_theta, S& d_omega) {
    const auto rr = model_.rates<S, RatesScope::kMechanics>(pm, x, EmaInputs<In>{i, force});
    d_theta = rr.derivative.theta;
    d_omega = rr.derivative.omega;
  };
  S a1, b1, a2, b2, a3, b3, a4, b4;
  f({theta, omega, S(ta), S(ta)}, u.i0, u.f0, a1, b1);
  f({theta + 0.5 * h * a1, omega + 0.5 * h * b1, S(ta), S(ta)}, u.im, u.fm, a2, b2);
  f({theta + 0.5 * h * a2, omega + 0.5 * h * b2, S(ta), S(ta)}, u.im, u.fm, a3, b3);
  f({theta + h * a3, omega + h * b3, S(ta), S(ta)}, u.i1, u.f1, a4, b4);
  theta = theta + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  omega = omega + (h / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
}

template <int N>
bool EmaOutputError::mechanical_rows_in_lanes(const Series& s, std::size_t s_index,
                                              const Eigen::VectorXd& q, Eigen::VectorXd& r,
                                              Eigen::MatrixXd* J, std::size_t& done) const {
  using S = LaneDual<N>;
  const std::vector<S> pm =
      pass_parameters<S>(model_, q, free_, N, J ? mechanical_columns_ : std::vector<int>{});
  const double ta = parameter_value(pm[kAmbientTemperature]);
  const S rpr = pm[kScrewLead] / (2.0 * M_PI);
  const int rows_per_step = s.has_x ? 2 : 1;
  const std::size_t segments = segment_count(s);  // one-step: two samples each, tiling
  // Lane l's residual e goes to row `row + l rows_per_step`, its derivatives to the Jacobian.
  const auto put = [&](const S& e, Eigen::Index row) {
    for (int l = 0; l < 4; ++l) {
      r[row + l * rows_per_step] = e.v[l];
      if (J)
        for (int d = 0; d < N; ++d)
          (*J)(row + l * rows_per_step, mechanical_columns_[static_cast<std::size_t>(d)]) =
              e.d[static_cast<std::size_t>(d)][l];
    }
  };
  for (done = 0; done + 4 <= segments; done += 4) {
    const std::size_t k = 2 * done;  // segment done + l runs from sample k + 2 l
    const Lanes w1 = every_other(s.w, k + 1);
    const Lanes x0 = s.has_x ? every_other(s.x, k) : Lanes::Zero();
    const Lanes x1 = s.has_x ? every_other(s.x, k + 1) : Lanes::Zero();
    S theta = x0 / rpr, omega = S(every_other(s.w, k));
    shaft_step(pm, ta, step_inputs_every_other(s, k), s.h, theta, omega);
    const Eigen::Index row =
        mechanical_row_[s_index] + static_cast<Eigen::Index>(done) * rows_per_step;
    const S ew = (omega - w1) / sigma_w_[s_index];
    if (!ew.v.allFinite()) return false;
    put(ew, row);
    if (s.has_x) put((rpr * theta - x1) / sigma_x_[s_index], row + 1);
  }
  return true;
}

template <class S>
bool EmaOutputError::mechanical_rows(const Series& s, std::size_t s_index, const std::vector<S>& pm,
                                     double ta, int n_main, int nd_mech, bool projected,
                                     std::size_t first_segment, Eigen::VectorXd& r,
                                     Eigen::MatrixXd* J) const {
  constexpr bool kDual = !std::is_same_v<S, double>;
  const S rpr = pm[kScrewLead] / (2.0 * M_PI);
  const std::size_t L = segment_length(s);
  const int rows_per_step = s.has_x ? 2 : 1;
  const Eigen::Index n_rows = static_cast<Eigen::Index>((L - 1) * rows_per_step);
  int row = mechanical_row_[s_index] + static_cast<int>(first_segment * n_rows);
  // Derivative columns d of a segment's rows go to the Jacobian's column mechanical_columns_[d].
  const auto put = [&](Eigen::Index n_rows, const Eigen::MatrixXd& D) {
    for (int d = 0; d < n_main; ++d)
      J->col(mechanical_columns_[static_cast<std::size_t>(d)]).segment(row, n_rows) = D.col(d);
  };
  Eigen::MatrixXd seg_d(kDual ? n_rows : 0, nd_mech);
  Eigen::VectorXd seg_r(n_rows);
  for (std::size_t k0 = first_segment * segment_stride(s); k0 + L <= s.w.size();
       k0 += segment_stride(s)) {
    S theta = (s.has_x ? s.x[k0] : 0.0) / rpr, omega = constant<S>(s.w[k0], nd_mech);
    if constexpr (kDual)
      if (projected) {
        theta.derivatives()[n_main] += 1.0;
        omega.derivatives()[n_main + 1] = 1.0;
      }
    for (std::size_t j = 1; j < L; ++j) {
      shaft_step(pm, ta, step_inputs(s, k0 + j - 1), s.h, theta, omega);
      const Eigen::Index rw = static_cast<Eigen::Index>((j - 1) * rows_per_step);
      const S ew = (omega - s.w[k0 + j]) / sigma_w_[s_index];
      seg_r[rw] = value_of(ew);
      if constexpr (kDual) seg_d.row(rw) = ew.derivatives().head(nd_mech).transpose();
      if (s.has_x) {
        const S ex = (rpr * theta - s.x[k0 + j]) / sigma_x_[s_index];
        seg_r[rw + 1] = value_of(ex);
        if constexpr (kDual) seg_d.row(rw + 1) = ex.derivatives().head(nd_mech).transpose();
      }
    }
    if (!seg_r.allFinite()) return false;
    // Variable projection of the two initial-state corrections (segments of 3 samples or more;
    // a one-step segment keeps the measured state as it is).
    bool done = false;
    if constexpr (kDual)
      if (projected && L > 2) {
        const Eigen::MatrixXd N = seg_d.rightCols(2);
        const Eigen::Matrix2d NtN = N.transpose() * N;
        if (NtN.determinant() > 1e-300) {
          const Eigen::LDLT<Eigen::Matrix2d> ldlt(NtN);
          r.segment(row, n_rows) = seg_r - N * ldlt.solve(N.transpose() * seg_r);
          if (J) {
            const Eigen::MatrixXd Jm = seg_d.leftCols(n_main);
            put(n_rows, Jm - N * ldlt.solve(N.transpose() * Jm));
          }
          done = true;
        }
      }
    if (!done) {
      r.segment(row, n_rows) = seg_r;
      if constexpr (kDual)
        if (J) put(n_rows, seg_d.leftCols(n_main));
    }
    row += static_cast<int>(n_rows);
  }
  return true;
}

// evaluate (ema_output_error.cpp) dispatches to these (with_directions).
template bool EmaOutputError::mechanical_pass<double>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                      Eigen::MatrixXd*, bool) const;
template bool EmaOutputError::mechanical_pass<Dual8>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                     Eigen::MatrixXd*, bool) const;
template bool EmaOutputError::mechanical_pass<Dual16>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                      Eigen::MatrixXd*, bool) const;
template bool EmaOutputError::mechanical_pass<Dual>(const Eigen::VectorXd&, Eigen::VectorXd&,
                                                    Eigen::MatrixXd*, bool) const;

}  // namespace emadiag::detail
