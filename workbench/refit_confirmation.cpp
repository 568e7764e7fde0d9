#include "workbench/refit_confirmation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "lib/model/effects_catalog.h"
#include "workbench/explain_context.h"

namespace emadiag::explain_steps {

namespace {

// The rows away from the power flow's switch: speed and position rows whose |tau_s omega| is at
// least kPowerFlowSaturated times its smoothing (the blend there is 0 or 1), and every thermal
// row (the screw's loss heats the nut whatever the switch does).
std::vector<Eigen::Index> off_switch_rows(const Context& x, const ModelFit& f) {
  const double far = kPowerFlowSaturated * x.model.power_flow_width();
  std::vector<Eigen::Index> out;
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const ResidualRow& row = f.rows[k];
    const bool mechanical = row.channel == "velocity" || row.channel == "position";
    if (!mechanical || std::abs(x.model.rod_per_radian() * row.load * row.speed) >= far)
      out.push_back(static_cast<Eigen::Index>(k));
  }
  return out;
}

// The speed and position rows outside the slowest quarter of them: |omega| at or above that
// quarter's top (returned), where an effect whose torque is as large where the motor turns fast
// (EffectTraits::acts_where_fast) acts as much as near the reversals.
std::pair<std::vector<Eigen::Index>, double> at_speed_rows(const ModelFit& f) {
  std::vector<double> speeds;
  for (const ResidualRow& row : f.rows)
    if (row.channel == "velocity" || row.channel == "position")
      speeds.push_back(std::abs(row.speed));
  if (speeds.empty()) return {{}, 0.0};
  auto quarter = speeds.begin() + static_cast<std::ptrdiff_t>(speeds.size() / 4);
  std::nth_element(speeds.begin(), quarter, speeds.end());
  const double slowest = *quarter;
  std::vector<Eigen::Index> out;
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const ResidualRow& row = f.rows[k];
    if ((row.channel == "velocity" || row.channel == "position") && std::abs(row.speed) >= slowest)
      out.push_back(static_cast<Eigen::Index>(k));
  }
  return {out, slowest};
}

// The speed and position rows below and above their median rod position, or nothing when the
// recordings hold no position (every row's is 0).
std::optional<std::pair<std::vector<Eigen::Index>, std::vector<Eigen::Index>>> stroke_halves(
    const ModelFit& f) {
  std::vector<double> x;
  for (const ResidualRow& row : f.rows)
    if (row.channel == "velocity" || row.channel == "position") x.push_back(row.position);
  if (x.empty() || std::all_of(x.begin(), x.end(), [](double v) { return v == 0.0; }))
    return std::nullopt;
  auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  const double median = *mid;
  std::pair<std::vector<Eigen::Index>, std::vector<Eigen::Index>> out;
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const ResidualRow& row = f.rows[k];
    if (row.channel != "velocity" && row.channel != "position") continue;
    (row.position < median ? out.first : out.second).push_back(static_cast<Eigen::Index>(k));
  }
  return out;
}

// 2. Refit the model with sc's effect against its group refitted without it, from the same
// start (identification weights the rows from its start model's K_t and J, so only fits from one
// start have comparable costs), and score the cost drop by BIC, in all and away from the rows in
// `unresolved_at`.
void confirm(const Context& x, Screened& sc, RefitsWithout& without,
             const std::vector<Eigen::Index>& unresolved_at) {
  CandidateEffect& c = sc.c;
  const std::vector<std::string>& group = refit_group(c.effect);
  const double cost0 = without.result(group).summary.final_cost;
  const Effect& e = find_effect(c.effect);
  sc.refit_dof = static_cast<int>(refitted_of(e).size());  // the screen's, and fitted shapes
  const auto delta_bic = [&](double drop) { return delta_bic_of(x, drop, sc.refit_dof); };
  // Refitted at the screen's best point of its shape grid, and then, if that refit confirms the
  // effect, at every other point whose screen is significant too; the best refit counts. The
  // screen's choice alone misled: at 1 kHz, with Stribeck friction in the truth at 5 rad/s, the
  // reversals' misfit made the screen pick 1 rad/s, and that refit (dBIC +231) lost to Coulomb
  // friction's. A first refit that gains nothing ends the search: on nominal recordings each
  // further point cost a refit (1.5 s on 60 s) for the same nothing. The shapes the fit estimates
  // (a Stribeck speed) move from their grid point, so of the points that differ only in them the
  // best screened is refitted alone: from 1, 5 and 20 rad/s the Stribeck refits of the foreign
  // stand met at one optimum per exponent.
  const auto held_part = [&](const std::vector<double>& shape) {
    std::vector<double> out;
    for (const auto& [s, v] : shape_values(e, shape))
      if (!s->fitted_by_identification) out.push_back(v);
    return out;
  };
  std::vector<std::vector<double>> shapes{sc.shape};
  std::map<std::vector<double>, std::pair<double, std::vector<double>>> best_start;
  for (const auto& [shape, p] : sc.shape_screens) {
    if (p > x.o.p_screen || held_part(shape) == held_part(sc.shape)) continue;
    const auto [it, fresh] = best_start.try_emplace(held_part(shape), p, shape);
    if (!fresh && p < it->second.first) it->second = {p, shape};
  }
  for (const auto& [held, start] : best_start) shapes.push_back(start.second);
  std::optional<IdentificationResult> with;
  for (const std::vector<double>& shape : shapes) {
    if (with && delta_bic(cost0 - with->summary.final_cost) <= x.o.min_delta_bic) break;
    const EmaModel m = with_shape(x.model, e, shape);
    IdentificationResult r =
        identify_parameters(m, x.prepared, refit_options(x.o, m, group, refitted_of(e)));
    if (!with || r.summary.final_cost < with->summary.final_cost)
      with = std::move(r), sc.shape = shape;
  }
  c.refitted = true;
  sc.refitted_shape.clear();
  for (const auto& [s, v] : shape_values(e, sc.shape))
    sc.refitted_shape.push_back(with->model.parameter(std::string(s->name)));
  sc.cost_with = with->summary.final_cost;
  const double drop = std::max(0.0, cost0 - with->summary.final_cost);
  c.explained_fraction = cost0 > 0 ? drop / cost0 : 0.0;
  c.delta_bic = delta_bic(drop);
  const ModelFit fit_with =
      evaluate_model_fit(with->model, x.prepared, {}, x.o.identification, &x.model);
  sc.excess_with = channel_excess(fit_with);
  const double unresolved = cost_drop_on(unresolved_at, without.fit(group), fit_with);
  c.unresolved_share = drop > 0 ? std::clamp(unresolved / drop, 0.0, 1.0) : 0.0;
  c.delta_bic_resolved = delta_bic(drop - std::max(0.0, unresolved));
  sc.delta_bic_off_switch =
      delta_bic(cost_drop_on(off_switch_rows(x, fit_with), without.fit(group), fit_with));
  const auto [fast, slowest] = at_speed_rows(fit_with);
  sc.delta_bic_at_speed = delta_bic(cost_drop_on(fast, without.fit(group), fit_with));
  sc.slow_speed_rad_s = slowest;
  if (const auto halves = stroke_halves(fit_with))
    sc.stroke_half_drops = {cost_drop_on(halves->first, without.fit(group), fit_with),
                            cost_drop_on(halves->second, without.fit(group), fit_with)};
}

}  // namespace

std::vector<Eigen::Index> unresolved_rows(const ModelFit& f, const PreparedRecordings& prepared) {
  const std::vector<std::vector<double>>& times = prepared.unresolved_input_times();
  std::vector<Eigen::Index> out;
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    const ResidualRow& row = f.rows[i];
    if (row.channel != "velocity" && row.channel != "position") continue;
    const std::vector<double>& t = times[row.recording];
    const double h = prepared.speed_sample_period_s(row.recording);
    // the step into sample k + 1 reads samples k - 1 .. k + 2: a jump after sample k - 1, k or
    // k + 1 is in its stencil
    const auto it = std::lower_bound(t.begin(), t.end(), row.time_s - 2.5 * h);
    if (it != t.end() && *it <= row.time_s - 0.5 * h) out.push_back(static_cast<Eigen::Index>(i));
  }
  return out;
}

double base_refit_gain(const Context& x, RefitsWithout& without,
                       const std::vector<Eigen::Index>& unresolved_at) {
  const auto mechanical_cost = [&](const ModelFit& f) {
    double c = 0;
    for (std::size_t k = 0; k < f.rows.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      if ((f.rows[k].channel == "velocity" || f.rows[k].channel == "position") &&
          !std::binary_search(unresolved_at.begin(), unresolved_at.end(), i))
        c += 0.5 * f.r[i] * f.r[i];
    }
    return c;
  };
  const double mech0 = mechanical_cost(x.f0);
  const double mech1 = mechanical_cost(without.fit(kMechanicalGroup));
  return mech0 > 0 ? std::max(0.0, 1.0 - mech1 / mech0) : 0.0;
}

void confirm_leaders(const Context& x, std::vector<Screened>& screened, RefitsWithout& without,
                     const std::vector<Eigen::Index>& unresolved_at) {
  int refitted = 0;
  double best_bic = -std::numeric_limits<double>::infinity();
  for (Screened& sc : screened) {
    if (sc.kinematic) {
      best_bic = std::max(best_bic, sc.c.delta_bic);
      continue;
    }
    if (refitted >= x.o.refits) break;
    if (!sc.cannot_show.empty()) continue;
    if (sc.c.p_value > x.o.p_screen || sc.c.score < x.o.outscored * best_bic) continue;
    ++refitted;
    confirm(x, sc, without, unresolved_at);
    best_bic = std::max(best_bic, sc.c.delta_bic);
  }
  std::stable_sort(screened.begin(), screened.end(), [](const Screened& a, const Screened& b) {
    if (a.c.refitted != b.c.refitted) return a.c.refitted;
    return a.c.refitted ? a.c.delta_bic_resolved > b.c.delta_bic_resolved : a.c.score > b.c.score;
  });
}

}  // namespace emadiag::explain_steps
