#include "workbench/score_test.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "estimation/kinematic_parity.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/chi_square.h"
#include "lib/numerics/orthonormal_columns.h"
#include "workbench/explain_context.h"
#include "workbench/showability.h"

namespace emadiag::explain_steps {

namespace {

// Backlash acts on the rod alone, and the one-step rows take the rod from the LVDT at every
// step: it is screened and confirmed on the kinematic parity instead (LVDT against the
// integrated resolver speed, estimation/kinematic_parity.h), whose play search is its refit.
// dBIC = 2 f_k (cost_without - cost_with) - ln(f_k n), f_k from the parity residual's own lag-1
// autocorrelation with the play in. Empty for another effect, or without position and velocity.
std::optional<CandidateEffect> kinematic_candidate(const EmaModel& model,
                                                   const std::vector<Recording>& recordings,
                                                   const Effect& e, double min_delta_bic) {
  if (!parameter_with_role(e, ParameterRole::kinematic_play) || !has_kinematic_parity(recordings))
    return std::nullopt;
  const KinematicParity p = kinematic_parity_of(model, recordings, true);
  CandidateEffect c;
  c.effect = std::string(e.name());
  c.dof = 1;
  const double f = p.effective_fraction();
  const double drop = std::max(0.0, p.cost_without - p.cost_with);
  c.score = 2.0 * f * drop;
  c.p_value = 1.0 - chi_square_cdf(c.score, 1.0);
  c.refitted = true;
  c.explained_fraction = p.cost_without > 0 ? drop / p.cost_without : 0.0;
  c.delta_bic = c.score - std::log(std::max(2.0, f * static_cast<double>(p.samples)));
  c.delta_bic_resolved = c.delta_bic;
  c.evidence = fmt::format(
      "{}; the rod's position against the screw's travel integrated from the speed (kinematic "
      "parity) {} a play of {:.1f} +- {:.1f} um: {}; it removes {:.1f} % of that residual's "
      "variance (chi2 = {:.1f} on 1 dof, dBIC {:+.1f}; residual lag-1 autocorrelation {:.2f} -> "
      "{:.2f})",
      e.summary(), c.delta_bic > min_delta_bic ? "shows" : "is best fitted with", 1e6 * p.gap_m,
      1e6 * p.gap_stderr_m,
      p.flank == PlayFlank::load_force
          ? "the load's force holds the rod against one flank, and the rod crosses the gap where "
            "the force changes sign"
          : "the rod stands while the nut crosses it at every reversal",
      100 * c.explained_fraction, c.score, c.delta_bic, p.lag1_without, p.lag1_with);
  return c;
}

// The model's own columns (the base parameters and the nuisance initial temperatures) with
// effect e added at its absent values, projected out once for all of e's shape grid: at the absent
// values the residual and those columns do not depend on e's shapes, so only e's own columns
// differ from one grid point to the next. (They are the columns in e's structure: with a
// back-driven efficiency of its own, the efficiency's column is the driving one's.)
struct BaseProjection {
  Eigen::MatrixXd Qb;      // orthonormal basis of S_b
  Eigen::VectorXd r_perp;  // the residual with S_b's span projected out
};

BaseProjection base_projection(const ModelFit& f, Eigen::Index nb) {
  const auto nn = static_cast<Eigen::Index>(f.nuisance_columns);
  Eigen::MatrixXd Sb(f.J.rows(), nb + nn);
  Sb << f.J.leftCols(nb), f.J.rightCols(nn);
  BaseProjection out;
  // one Q_b: the difference of two projections would carry the rounding of two factorizations
  out.Qb = orthonormal_columns(Sb);
  out.r_perp = f.r - out.Qb * (out.Qb.transpose() * f.r);
  return out;
}

// The score statistic T = f |Q_e^T r_perp|^2 of the candidate's columns S_e against S_b.
struct ProjectedScore {
  double T = 0;
  Eigen::MatrixXd Qe;    // the candidate's sensitivities with S_b projected out, orthonormal
  double surviving = 0;  // |S_e perp| / |S_e|
  bool blind = false;    // S_e = 0
};

ProjectedScore projected_score(const BaseProjection& b, const Eigen::MatrixXd& Se, double f_eff) {
  const Eigen::MatrixXd Se_perp = Se - b.Qb * (b.Qb.transpose() * Se);
  ProjectedScore out;
  out.Qe = orthonormal_columns(Se_perp);
  out.T = f_eff * (out.Qe.transpose() * b.r_perp).squaredNorm();  // 2 f d_e
  out.surviving = Se.norm() > 0 ? Se_perp.norm() / Se.norm() : 0.0;
  out.blind = Se.norm() == 0.0;
  return out;
}

// 1. The screen of effect e at the best of its shape grid: d_e = 1/2 |P[Se_perp] r_perp|^2, with
// S_b's span (the model's own columns and the nuisances) projected out of both.
Screened screen_effect(const Context& x, const std::vector<std::string>& base, const Effect& e) {
  const std::vector<std::string> own = free_of(e);
  Screened best;
  best.c.effect = std::string(e.name());
  best.c.score = -1;
  best.c.dof = static_cast<int>(own.size());
  const auto nb = static_cast<Eigen::Index>(base.size()),
             ne = static_cast<Eigen::Index>(own.size());
  // the grid's points whose angle period the samples resolve (all, if none: the screen then
  // reports on an effect the recording cannot show)
  std::vector<std::vector<double>> grid, resolved;
  for (const auto& shape : shape_grid(e))
    (angle_period_resolved(x, e, shape) ? resolved : grid).push_back(shape);
  if (!resolved.empty()) grid = std::move(resolved);
  std::optional<BaseProjection> b;
  for (const auto& shape : grid) {
    // the first point with the base columns too (one Jacobian of them for the whole grid)
    std::vector<std::string> cols = own;
    if (!b) cols.insert(cols.begin(), base.begin(), base.end());
    const ModelFit f =
        evaluate_model_fit(with_absent(x.model, e, shape), x.prepared, cols, x.o.identification);
    if (!b) b = base_projection(f, nb);
    ProjectedScore ps =
        projected_score(*b, f.J.middleCols(static_cast<Eigen::Index>(cols.size()) - ne, ne), x.f);
    const double p = 1.0 - chi_square_cdf(ps.T, static_cast<double>(ne));
    best.shape_screens.emplace_back(shape, p);
    if (ps.T > best.c.score) {
      best.c.score = ps.T;
      best.c.p_value = p;
      best.basis = std::move(ps.Qe);
      best.shape = shape;
      best.surviving = ps.surviving;
      best.blind = ps.blind;
    }
  }
  return best;
}

}  // namespace

double back_driven_share(const EmaModel& m, const ModelFit& f) {
  double back = 0, rows = 0;
  for (const ResidualRow& row : f.rows)
    if (row.channel == "velocity") {
      rows += 1;
      if (power_flow(m.rod_per_radian(), row.load, row.speed, m.power_flow_width()) < -5.0)
        back += 1;
    }
  return rows > 0 ? back / rows : 0.0;
}

std::vector<Screened> screen_candidates(const Context& x) {
  const std::vector<std::string> base = base_columns(x.model, x.f0, x.o.identification.fixed);
  const double back_driven = back_driven_share(x.model, x.f0);
  std::vector<Screened> screened;
  for (const Effect* e : effects_catalog()) {
    if (!may_name_as_missing(x.model, *e)) continue;
    if (!x.o.candidates.empty() &&
        std::find(x.o.candidates.begin(), x.o.candidates.end(), e->name()) == x.o.candidates.end())
      continue;
    MissingExcitation m = missing_excitation(x, *e, back_driven);
    // the kinematic parity tests play only where the motor's angle is measured apart from the rod
    const bool parity_meaningful = m.reason.empty() || !e->traits().needs_a_motor_side_angle;
    auto k = parity_meaningful ? kinematic_candidate(x.model, x.recordings, *e, x.o.min_delta_bic)
                               : std::nullopt;
    if (k) {
      Screened sc;
      sc.c = std::move(*k);
      sc.kinematic = true;
      screened.push_back(std::move(sc));
    } else {
      screened.push_back(screen_effect(x, base, *e));
    }
    screened.back().cannot_show = std::move(m.reason);
    screened.back().needs = std::move(m.needs);
  }
  std::sort(screened.begin(), screened.end(),
            [](const Screened& a, const Screened& b) { return a.c.score > b.c.score; });
  return screened;
}

}  // namespace emadiag::explain_steps
