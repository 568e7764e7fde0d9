#include "workbench/explain.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "estimation/kinematic_parity.h"
#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/chi_square.h"
#include "lib/numerics/effective_fraction.h"
#include "lib/numerics/noise_sigma.h"
#include "lib/numerics/orthonormal_columns.h"
#include "workbench/excitation.h"
#include "workbench/friction_signature.h"

namespace emadiag {
namespace {

// The speed and position rows (of any fit on these recordings: the row layout is the data's) whose
// one-step prediction spans a step where the current or the load jumps within a sample
// (unresolved_input_times). There the base model misses by tens of sigma, and an effect that is
// not in the truth can buy a large cost drop at exactly those rows.
std::vector<Eigen::Index> unresolved_rows(const ModelFit& f,
                                          const std::vector<Recording>& recordings) {
  const std::vector<std::vector<double>> times = unresolved_input_times(recordings);
  std::vector<double> steps;  // each recording's one-step interval [s]
  for (const Recording& r : recordings)
    steps.push_back(1.0 / r.group_of("velocity")->sample_rate_hz());
  std::vector<Eigen::Index> out;
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    const ResidualRow& row = f.rows[i];
    if (row.channel != "velocity" && row.channel != "position") continue;
    const std::vector<double>& t = times[row.recording];
    const double h = steps[row.recording];
    // the step into sample k + 1 reads samples k - 1 .. k + 2: a jump after sample k - 1, k or
    // k + 1 is in its stencil
    const auto it = std::lower_bound(t.begin(), t.end(), row.time_s - 2.5 * h);
    if (it != t.end() && *it <= row.time_s - 0.5 * h) out.push_back(static_cast<Eigen::Index>(i));
  }
  return out;
}

// A candidate whose refit's gain clears the information criterion and is large enough to matter.
bool confirmed_by_refit(const CandidateEffect& c, const ExplainOptions& o) {
  return c.refitted && c.delta_bic > o.min_delta_bic &&
         c.explained_fraction >= o.min_explained_fraction;
}

// Confirmed, and not only at the steps where an input jumps within a sample: there the one-step
// prediction misses on nominal data too (unresolved_input_times), so a gain there shows nothing.
bool confirmed_on_resolved_rows(const CandidateEffect& c, const ExplainOptions& o) {
  return confirmed_by_refit(c, o) && c.delta_bic_resolved > o.min_delta_bic;
}

// The cost drop from fit a to fit b on the given rows: sum of 1/2 (r_a^2 - r_b^2).
double cost_drop_on(const std::vector<Eigen::Index>& rows, const ModelFit& a, const ModelFit& b) {
  double drop = 0;
  for (Eigen::Index i : rows) drop += 0.5 * (a.r[i] * a.r[i] - b.r[i] * b.r[i]);
  return drop;
}

// The largest canonical correlation between the spans of two orthonormal bases.
double canonical_correlation(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(a.transpose() * b).singularValues()(0);
}

/// The model's own fitted columns: every parameter but shapes, the lead without position, and
/// those the user holds (explain --fix: the datasheet's values, which no refit moves either).
std::vector<std::string> base_columns(const EmaModel& m, const ModelFit& f,
                                      const std::vector<std::string>& held) {
  std::vector<std::string> out;
  const bool thermal = f.sigma.count("temp_nut") > 0, position = f.sigma.count("position") > 0;
  for (const Parameter& p : m.parameters().all()) {
    if (p.is_shape()) continue;
    if (std::count(held.begin(), held.end(), p.name)) continue;
    if (!position && p.name == "screw_lead_m") continue;
    if (!thermal && p.is_thermal()) continue;
    out.push_back(p.name);
  }
  return out;
}

/// Model with `e` added at its defaults and its shape parameters at `shape`, in order.
EmaModel with_shape(const EmaModel& m, const Effect& e, const std::vector<double>& shape) {
  EmaModel out = m;
  out.add_effect(std::string(e.name()));
  std::size_t k = 0;
  for (const ParameterSpec& s : e.parameters())
    if (s.is_shape() && k < shape.size())
      out.parameters().set_value(std::string(s.name), shape[k++]);
  return out;
}

/// Model with `e` added at its absent values and the shape parameters at `shape` values.
EmaModel with_absent(const EmaModel& m, const Effect& e, const std::vector<double>& shape) {
  EmaModel out = with_shape(m, e, shape);
  for (const ParameterSpec& s : e.parameters()) {
    if (s.is_shape()) continue;
    const std::string name(s.name);
    if (!s.absent_at.empty())
      out.parameters().set_value(name, m.parameter(s.absent_at));
    else
      out.parameters().set_value(name, s.absent_value);
  }
  return out;
}

/// The model's effect that estimates the load (EffectTraits::models_the_load); nullptr if none.
const Effect* load_effect_of(const EmaModel& m) {
  for (const Effect* e : m.effects())
    if (e->traits().models_the_load) return e;
  return nullptr;
}

/// The shape values tried in the screen: every combination of the shapes' refit grids (a shape
/// without one at its default), in the order of the effect's parameters.
std::vector<std::vector<double>> shape_grid(const Effect& e) {
  std::vector<std::vector<double>> grid{{}};
  for (const ParameterSpec& s : e.parameters()) {
    if (!s.is_shape()) continue;
    const std::vector<double> values =
        s.refit_grid.empty() ? std::vector<double>{s.default_value}
                             : std::vector<double>(s.refit_grid.begin(), s.refit_grid.end());
    std::vector<std::vector<double>> next;
    for (const std::vector<double>& head : grid)
      for (double v : values) {
        next.push_back(head);
        next.back().push_back(v);
      }
    grid = std::move(next);
  }
  return grid;
}

std::vector<std::string> free_of(const Effect& e) {
  std::vector<std::string> out;
  for (const ParameterSpec& s : e.parameters())
    if (!s.is_shape()) out.emplace_back(s.name);
  return out;
}

/// The parameters a refit frees with a candidate of domain d: the base parameters it trades off
/// with (parameters_refitted_with), so that with and without the effect are fitted alike.
const std::vector<std::string>& refit_group(ParameterDomain d) {
  static const std::vector<std::string> mechanical =
      parameters_refitted_with(ParameterDomain::mechanical);
  static const std::vector<std::string> thermal =
      parameters_refitted_with(ParameterDomain::thermal);
  return d == ParameterDomain::thermal ? thermal : mechanical;
}
ParameterDomain domain_of(const std::string& effect) {
  return domain_of(find_effect(effect));
}
const std::vector<std::string>& refit_group(const std::string& effect) {
  return refit_group(domain_of(effect));
}
const std::vector<std::string>& kMechanicalGroup = refit_group(ParameterDomain::mechanical);
const std::vector<std::string>& kThermalGroup = refit_group(ParameterDomain::thermal);

/// Identification options freeing only `group` and `own`, with every row: dBIC compares two
/// fits' objectives over the same rows, which leaving out outlying rows (each fit its own, and
/// the misfit a missing effect causes among them) would break. The input-noise term stays unless
/// ExplainOptions::compensated_refits is off (doc/decisions.md §54).
IdentificationOptions refit_options(const ExplainOptions& x, const EmaModel& m,
                                    const std::vector<std::string>& group,
                                    const std::vector<std::string>& own) {
  IdentificationOptions o = x.identification;
  o.compensate_input_noise = x.compensated_refits && o.compensate_input_noise;
  o.outlier_sigma = 0.0;
  o.hold_undetermined = false;  // the same parameters in the fits with and without a candidate
  // An estimated load (unmeasured_load) trades with the mechanics as the measured one cannot: it
  // is refitted with them.
  std::vector<std::string> load;
  if (&group == &kMechanicalGroup)
    for (const Effect* e : m.effects())
      if (e->traits().models_the_load)
        for (const ParameterSpec& p : e->parameters()) load.emplace_back(p.name);
  for (const Parameter& p : m.parameters().all())
    if (!std::count(group.begin(), group.end(), p.name) &&
        !std::count(own.begin(), own.end(), p.name) &&
        !std::count(load.begin(), load.end(), p.name))
      o.fixed.push_back(p.name);
  return o;
}

double lag1(const ModelFit& f) {
  std::vector<double> r;
  for (std::size_t k = 0; k < f.rows.size(); ++k)
    if (f.rows[k].channel == "velocity") r.push_back(f.r[static_cast<Eigen::Index>(k)]);
  if (r.size() < 3) return 0.0;
  return autocorrelation(r, 1)[1];
}

/// Per channel: the cost above white noise, and the share of it in 1 s window means.
struct ChannelExcess {
  std::string channel;
  double excess = 0, trend_share = 0;
};
std::vector<ChannelExcess> channel_excess(const ModelFit& f) {
  std::map<std::string, std::pair<double, double>> cost_n;
  std::map<std::pair<std::string, long>, std::pair<double, double>> windows;
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const double r = f.r[static_cast<Eigen::Index>(k)];
    auto& c = cost_n[f.rows[k].channel];
    c.first += r * r, c.second += 1;
    auto& w = windows[{f.rows[k].channel, static_cast<long>(f.rows[k].time_s) +
                                              100000L * static_cast<long>(f.rows[k].recording)}];
    w.first += r, w.second += 1;
  }
  std::vector<ChannelExcess> out;
  for (const auto& [ch, c] : cost_n) {
    double trend = 0;
    for (const auto& [key, w] : windows)
      if (key.first == ch) trend += w.first * w.first / w.second;
    const double excess = std::max(0.0, c.first - c.second);
    out.push_back({ch, excess, excess > 0 ? std::min(1.0, trend / c.first) : 0.0});
  }
  return out;
}

// A sensor fault on `channel` as the competing explanation of its misfit: a step or a ramp of
// that sensor from an onset. The onset and kind are the best of 40 onsets by the first-order
// gain on fit `f` (at its optimum over its columns, so the fault's column needs only their span
// projected out: gain = 1/2 (a_perp . r)^2 / |a_perp|^2); then the sensor is corrected by the
// fitted fault and the group refitted, three times (a drifting RTD bends the thermal parameters
// far from where the fault's refit puts them, so the first-order gain alone was a third of it).
struct SensorFaultFit {
  double onset_s = 0;
  bool ramp = false;
  double gain = 0;  ///< cost drop against f's fit
};
Eigen::VectorXd fault_column(const ModelFit& f, const std::string& channel, double onset,
                             bool ramp) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(f.r.size());
  for (std::size_t k = 0; k < f.rows.size(); ++k)
    if (f.rows[k].channel == channel && f.rows[k].time_s >= onset)
      a[static_cast<Eigen::Index>(k)] = ramp ? f.rows[k].time_s - onset : 1.0;
  return a;
}
// The fault column's least-squares coefficient on f's weighted residual and its cost drop, with
// f's columns (orthonormal basis Q) refitted alongside.
std::pair<double, double> fault_coefficient(const ModelFit& f, const Eigen::MatrixXd& Q,
                                            Eigen::VectorXd a) {
  if (Q.cols() > 0) a -= Q * (Q.transpose() * a);
  const double aa = a.squaredNorm(), ar = a.dot(f.r);
  return aa > 0 ? std::pair{ar / aa, 0.5 * ar * ar / aa} : std::pair{0.0, 0.0};
}
// `model` is the start of every refit, `refitted` the group's refit without the fault.
SensorFaultFit sensor_fault_fit(const EmaModel& model, const EmaModel& refitted,
                                const std::vector<Recording>& recordings,
                                const IdentificationOptions& group_options,
                                const std::vector<std::string>& group, const std::string& channel) {
  const ModelFit f = evaluate_model_fit(refitted, recordings, group, group_options);
  const Eigen::MatrixXd Q = orthonormal_columns(f.J);
  double t0 = INFINITY, t1 = -INFINITY;
  for (const ResidualRow& row : f.rows)
    if (row.channel == channel) t0 = std::min(t0, row.time_s), t1 = std::max(t1, row.time_s);
  SensorFaultFit best;
  if (!(t1 > t0)) return best;
  for (int j = 0; j < 40; ++j)
    for (const bool ramp : {false, true}) {
      const double onset = t0 + (t1 - t0) * j / 40.0;
      const double gain = fault_coefficient(f, Q, fault_column(f, channel, onset, ramp)).second;
      if (gain > best.gain) best = {onset, ramp, gain};
    }
  // r = (model - measured) / s on this channel's rows (s the rows' own weight, which is not the
  // sample's sigma when a row is a window mean): measured + c s a(t) takes c a out of r
  double dr = 0, rr = 0;
  {
    const auto& [measured, modelled] = f.channels.at(channel);
    std::size_t m = 0;
    for (std::size_t k = 0; k < f.rows.size() && m < measured.size(); ++k)
      if (f.rows[k].channel == channel) {
        const double r = f.r[static_cast<Eigen::Index>(k)];
        dr += (modelled[m] - measured[m]) * r, rr += r * r, ++m;
      }
  }
  const double sigma = rr > 0 ? dr / rr : 0.0;
  std::vector<Recording> corrected = recordings;
  ModelFit g = f;
  for (int iteration = 0; iteration < 3; ++iteration) {
    const double dc = fault_coefficient(g, orthonormal_columns(g.J),
                                        fault_column(g, channel, best.onset_s, best.ramp))
                          .first;
    for (Recording& rec : corrected)
      for (RateGroup& grp : rec.groups)
        if (grp.has(channel)) {
          std::vector<double>& x = grp.channel(channel).samples;
          for (std::size_t k = 0; k < x.size(); ++k) {
            const double dt = grp.time(k) - best.onset_s;
            if (dt >= 0) x[k] += dc * sigma * (best.ramp ? dt : 1.0);
          }
        }
    const IdentificationResult refit = identify_parameters(model, corrected, group_options);
    g = evaluate_model_fit(refit.model, corrected, group, group_options);
  }
  best.gain = std::max(best.gain, f.cost - g.cost);
  return best;
}

// The RMSE of a channel in the comparison [SI] (0 when it has none).
double rmse_of(const Comparison& c, const std::string& channel) {
  for (const ChannelComparison& ch : c.channels)
    if (ch.channel == channel) return ch.rmse;
  return 0.0;
}

// One sample's white noise on a channel (noise_sigma), the largest over the recordings [SI].
double sample_noise(const std::vector<Recording>& recordings, const std::string& channel) {
  double sigma = 0;
  for (const Recording& r : recordings)
    if (r.has(channel)) sigma = std::max(sigma, noise_sigma(r.channel(channel).samples));
  return sigma;
}

// The lowest sample rate of the speed channel over the recordings [Hz].
double slowest_speed_rate(const std::vector<Recording>& recordings) {
  double rate = INFINITY;
  for (const Recording& r : recordings)
    if (const RateGroup* g = r.group_of("velocity")) rate = std::min(rate, g->sample_rate_hz());
  return rate;
}

// The share of the speed rows at which the load back-drives the screw: power_flow below -5 (tau_s
// omega below -5 P_eps), where the power-flow blend gives the driving torque under 1 % of the
// weight for drive efficiencies of 0.5 to 0.95. Under a constant load that opposes the motion
// (F = F0 tanh(v / v_eps)) the power never flows back, and a back-drive efficiency acts only
// inside the blend at the reversals, where it looks like low-speed friction.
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

std::string regime_evidence(const Comparison& c) {
  const RegimeBin* worst = nullptr;
  double overall = 0, rows = 0;
  for (const RegimeBin& b : c.regimes)
    if (b.regime == "speed sign")
      overall += b.rms * b.rms * static_cast<double>(b.rows), rows += static_cast<double>(b.rows);
  overall = rows > 0 ? std::sqrt(overall / rows) : 0;
  for (const RegimeBin& b : c.regimes)
    if (!worst || b.rms > worst->rms) worst = &b;
  if (!worst || overall <= 0) return "";
  return fmt::format("the speed residual is largest {} (RMS {:.2f} against {:.2f} overall)",
                     worst->bin, worst->rms, overall);
}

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
      "parity) {} a play of {:.1f} +- {:.1f} um: the rod stands while the nut crosses it at "
      "every reversal; it removes {:.1f} % of that residual's variance (chi2 = {:.1f} on 1 dof, "
      "dBIC {:+.1f}; residual lag-1 autocorrelation {:.2f} -> {:.2f})",
      e.summary(), c.delta_bic > min_delta_bic ? "shows" : "is best fitted with", 1e6 * p.gap_m,
      1e6 * p.gap_stderr_m, 100 * c.explained_fraction, c.score, c.delta_bic, p.lag1_without,
      p.lag1_with);
  return c;
}

// What every stage reads: the inputs, the model's fit as given, and its effective sample size.
struct Context {
  const EmaModel& model;
  const std::vector<Recording>& recordings;
  const ExplainOptions& o;
  const ModelFit& f0;
  double f;  // effective sample fraction (1 - rho) / (1 + rho)
  double n;  // rows of f0
};

// A catalog effect the model lacks, with what the screen and the refit found of it.
struct Screened {
  CandidateEffect c;
  Eigen::MatrixXd basis;      // its sensitivities with S_b projected out, orthonormal
  std::vector<double> shape;  // the shape values of its best screen
  std::vector<std::pair<std::vector<double>, double>> shape_screens;  // each grid point's p-value
  double surviving = 1;     // |S_e perp| / |S_e|: what S_b leaves of its signature
  bool blind = false;       // S_e = 0: the residuals do not depend on it at all
  bool kinematic = false;   // screened and confirmed on the kinematic parity
  std::string cannot_show;  // why this recording cannot show it (then not refitted, not named)
  std::string needs;        // what it needs, when that is not its excitation (a channel)
  std::vector<ChannelExcess> excess_with;  // of its refit
  // dBIC of its refit on the rows away from the power flow's switch (off_switch_rows)
  double delta_bic_off_switch = 0;
  // dBIC of its refit on the speed and position rows outside the slowest quarter (at_speed_rows)
  double delta_bic_at_speed = 0;
  double slow_speed_rad_s = 0;  // the top of the slowest quarter's |omega|
  double cost_with = 0;         // its refit's final cost (refitted only)
};

// The score statistic T = f |Q_e^T r_perp|^2 of the candidate columns nb..nb+ne of f.J against
// the model's own (the first nb) and the nuisance columns.
struct ProjectedScore {
  double T = 0;
  Eigen::MatrixXd Qe;    // the candidate's sensitivities with S_b projected out, orthonormal
  double surviving = 0;  // |S_e perp| / |S_e|
  bool blind = false;    // S_e = 0
};
ProjectedScore projected_score(const ModelFit& f, Eigen::Index nb, Eigen::Index ne, double f_eff) {
  const auto nn = static_cast<Eigen::Index>(f.nuisance_columns);
  Eigen::MatrixXd Sb(f.J.rows(), nb + nn);
  Sb << f.J.leftCols(nb), f.J.rightCols(nn);
  const Eigen::MatrixXd Se = f.J.middleCols(nb, ne);
  const Eigen::VectorXd& r = f.r;
  // one Q_b: the difference of two projections would carry the rounding of two factorizations
  const Eigen::MatrixXd Qb = orthonormal_columns(Sb);
  const Eigen::VectorXd r_perp = r - Qb * (Qb.transpose() * r);
  const Eigen::MatrixXd Se_perp = Se - Qb * (Qb.transpose() * Se);
  ProjectedScore out;
  out.Qe = orthonormal_columns(Se_perp);
  out.T = f_eff * (out.Qe.transpose() * r_perp).squaredNorm();  // 2 f d_e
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
  const Eigen::Index nb = static_cast<Eigen::Index>(base.size()),
                     ne = static_cast<Eigen::Index>(own.size());
  for (const auto& shape : shape_grid(e)) {
    std::vector<std::string> cols = base;
    cols.insert(cols.end(), own.begin(), own.end());
    const ModelFit f =
        evaluate_model_fit(with_absent(x.model, e, shape), x.recordings, cols, x.o.identification);
    ProjectedScore ps = projected_score(f, nb, ne, x.f);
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

std::string samples_text(double n) {
  return fmt::format("{:g} sample{}", n, n == 1 ? "" : "s");
}

// The excitation this recording lacks for effect e (empty when it has it); `share` is
// back_driven_share of the recording.
std::string excitation_lacking(const Context& x, const Effect& e, double share) {
  if (e.needs_back_driven_power() && share < x.o.min_back_driven_share)
    return fmt::format(
        "the load back-drives the screw at {:.2f} % of the speed samples, fewer than "
        "{:.0f} %, so its term acts here only inside the power flow's switch at the "
        "reversals, where it looks like low-speed friction",
        100 * share, 100 * x.o.min_back_driven_share);
  if (e.mimics_efficiency_under_opposing_load() && share < x.o.min_back_driven_share) {
    const double samples = median_load_reversal_samples(x.recordings);
    if (samples < x.o.min_load_reversal_samples)
      return fmt::format(
          "the load always opposes the motion, so its torque acts here as a change of the "
          "efficiency except while the load reverses, in a median of {} (fewer than "
          "{:g}): the samples do not resolve those reversals",
          samples_text(samples), x.o.min_load_reversal_samples);
  }
  if (const std::string_view periods = e.traits().periods_per_rev_parameter; !periods.empty()) {
    double n = 0;
    for (const ParameterSpec& s : e.parameters())
      if (s.name == periods) n = s.default_value;
    const AnglePeriodResolution res =
        resolved_angle_period_share(x.recordings, n, x.o.min_samples_per_angle_period);
    if (res.share < x.o.min_resolved_angle_share)
      return fmt::format(
          "its torque repeats {:g} times a revolution, up to {:.3g} Hz at this recording's "
          "speeds, and the {:g} Hz samples hold {:g} or more samples a period at only {:.1f} % "
          "of the moving samples (fewer than {:.0f} %): above that its shape is aliased",
          n, res.fastest_hz, res.sample_rate_hz, x.o.min_samples_per_angle_period,
          100.0 * res.share, 100.0 * x.o.min_resolved_angle_share);
  }
  if (e.acts_at_low_speed_only()) {
    double band = 0;
    for (const auto& shape : shape_grid(e))
      for (double v : shape) band = std::max(band, v);
    const double samples = median_slow_pass_samples(x.recordings, band);
    if (samples < x.o.min_slow_pass_samples)
      return fmt::format(
          "the speed passes through |omega| < {:g} rad/s (the widest band tried) in a median "
          "of {}, fewer than {:g}, so the samples do not resolve how the friction "
          "falls off with speed",
          band, samples_text(samples), x.o.min_slow_pass_samples);
  }
  return "";
}

// Why this recording cannot show effect e: a channel it acts through is missing (then `needs`
// names the channel), or the excitation it needs is (empty when neither).
struct MissingExcitation {
  std::string reason, needs;
};

MissingExcitation missing_excitation(const Context& x, const Effect& e, double share) {
  if (e.traits().needs_a_motor_side_angle)
    if (const std::string from = velocity_derived_from(x.recordings); !from.empty())
      return {fmt::format("the recording's speed was derived from the rod ({}), so the motor and "
                          "the rod cannot disagree",
                          from),
              "a speed or angle channel measured at the motor"};
  if (e.depends_on_rotor_angle() && !has_kinematic_parity(x.recordings))
    return {
        "the recording has no rod position, and the one-step prediction takes the rotor "
        "angle it acts at from it",
        "a rod position channel"};
  if (e.traits().acts_on_the_screw_efficiency && x.model.models_the_load() &&
      std::any_of(x.recordings.begin(), x.recordings.end(),
                  [](const Recording& r) { return !r.has("load"); }))
    return {fmt::format("the load is not measured but estimated ({}), and a torque through the "
                        "screw's efficiency is a scale of the load torque: the fit takes any "
                        "change of it as load",
                        load_effect_of(x.model)->name()),
            "a load channel"};
  // a thermal effect (refitted with the thermal group) without thermal rows
  if (&refit_group(std::string(e.name())) == &kThermalGroup &&
      std::none_of(x.recordings.begin(), x.recordings.end(), has_temperatures))
    return {
        "the recording has no winding and nut temperatures, so there is no thermal row it "
        "could act on",
        "temp_motor and temp_nut channels"};
  return {excitation_lacking(x, e, share), ""};
}

// Every catalog effect the model lacks, best screen first.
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

// A refit group's parameters refitted without any candidate, from the model's start, and the
// fit of that refit: each computed once, when first asked for.
class RefitsWithout {
 public:
  explicit RefitsWithout(const Context& x) : x_(x) {}
  const IdentificationResult& result(const std::vector<std::string>& group) {
    auto it = results_.find(&group);
    if (it == results_.end())
      it = results_
               .emplace(&group, identify_parameters(x_.model, x_.recordings,
                                                    refit_options(x_.o, x_.model, group, {})))
               .first;
    return it->second;
  }
  const ModelFit& fit(const std::vector<std::string>& group) {
    auto it = fits_.find(&group);
    if (it == fits_.end())
      it = fits_
               .emplace(&group, evaluate_model_fit(result(group).model, x_.recordings, {},
                                                   x_.o.identification, &x_.model))
               .first;
    return it->second;
  }

 private:
  const Context& x_;
  std::map<const std::vector<std::string>*, IdentificationResult> results_;
  std::map<const std::vector<std::string>*, ModelFit> fits_;
};

// How far off the model's own parameters are here: the share of the speed and position cost
// that refitting the mechanical group alone removes (on those rows: the refit also refits the
// initial temperatures, which a step in a thermometer would credit to it), away from the rows in
// `unresolved_at` (sorted): a start from rest at 1 kHz misses by 97 sigma in one row, and the
// refit bought half the cost there on nominal recordings.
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

// The BIC's gain of a refit whose cost fell by `drop` with `dof` more free parameters: 2 f drop
// - dof ln(f n), f the effective sample fraction.
double delta_bic_of(const Context& x, double drop, int dof) {
  return 2.0 * x.f * std::max(0.0, drop) - dof * std::log(std::max(2.0, x.f * x.n));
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
  const auto delta_bic = [&](double drop) { return delta_bic_of(x, drop, c.dof); };
  // Refitted at the screen's best point of its shape grid, and then, if that refit confirms the
  // effect, at every other point whose screen is significant too; the best refit counts. The
  // screen's choice alone misled: at 1 kHz, with Stribeck friction in the truth at 5 rad/s, the
  // reversals' misfit made the screen pick 1 rad/s, and that refit (dBIC +231) lost to Coulomb
  // friction's. A first refit that gains nothing ends the search: on nominal recordings each
  // further point cost a refit (1.5 s on 60 s) for the same nothing.
  std::vector<std::vector<double>> shapes{sc.shape};
  for (const auto& [shape, p] : sc.shape_screens)
    if (shape != sc.shape && p <= x.o.p_screen) shapes.push_back(shape);
  std::optional<IdentificationResult> with;
  for (const std::vector<double>& shape : shapes) {
    if (with && delta_bic(cost0 - with->summary.final_cost) <= x.o.min_delta_bic) break;
    const EmaModel m = with_shape(x.model, e, shape);
    IdentificationResult r =
        identify_parameters(m, x.recordings, refit_options(x.o, m, group, free_of(e)));
    if (!with || r.summary.final_cost < with->summary.final_cost)
      with = std::move(r), sc.shape = shape;
  }
  c.refitted = true;
  sc.cost_with = with->summary.final_cost;
  const double drop = std::max(0.0, cost0 - with->summary.final_cost);
  c.explained_fraction = cost0 > 0 ? drop / cost0 : 0.0;
  c.delta_bic = delta_bic(drop);
  const ModelFit fit_with =
      evaluate_model_fit(with->model, x.recordings, {}, x.o.identification, &x.model);
  sc.excess_with = channel_excess(fit_with);
  const double unresolved = cost_drop_on(unresolved_at, without.fit(group), fit_with);
  c.unresolved_share = drop > 0 ? std::clamp(unresolved / drop, 0.0, 1.0) : 0.0;
  c.delta_bic_resolved = delta_bic(drop - std::max(0.0, unresolved));
  sc.delta_bic_off_switch =
      delta_bic(cost_drop_on(off_switch_rows(x, fit_with), without.fit(group), fit_with));
  const auto [fast, slowest] = at_speed_rows(fit_with);
  sc.delta_bic_at_speed = delta_bic(cost_drop_on(fast, without.fit(group), fit_with));
  sc.slow_speed_rad_s = slowest;
}

// Confirms the leaders significant at p_screen, at most `refits` of them, skipping those whose
// screen (the refit's first-order cost drop: 2 f d_e >= dBIC to first order) is far below a
// confirmed leader's dBIC; then orders refitted candidates by dBIC on the resolved rows (the
// naming order) ahead of the rest by screen.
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

// The evidence of a candidate in words. A candidate this recording cannot show (its cannot_show
// reason from the screen, or mostly absorbed by the model's own parameters and not confirmed by
// its refit on the rows the one-step prediction resolves) is said so, and its name and the
// excitation it needs go into `hidden`. Mostly absorbed but confirmed by the refit (against the
// model's own parameters refitted from the same start): what survives is real.
void describe(const Context& x, Screened& sc, const std::string& where,
              std::vector<std::string>& hidden) {
  CandidateEffect& c = sc.c;
  const Effect& e = find_effect(c.effect);
  if (sc.kinematic) return;
  if (sc.blind && sc.cannot_show.empty()) {
    c.evidence = fmt::format(
        "{}; the one-step residuals do not depend on it (its term acts on a state "
        "they take from the measurements), and the kinematic parity that shows it needs "
        "position and velocity: this recording cannot test it",
        e.summary());
    return;
  }
  std::string cannot_show = sc.cannot_show;
  if (cannot_show.empty() && sc.surviving < x.o.absorbed && !confirmed_on_resolved_rows(c, x.o)) {
    cannot_show = fmt::format(
        "{:.0f} % of its signature is what the model's own parameters "
        "already do",
        100 * (1 - sc.surviving));
    if (confirmed_by_refit(c, x.o))
      cannot_show += fmt::format(
          ", and its refit gains only at the steps where the current or load jumps within a "
          "sample, which the one-step prediction does not resolve (dBIC {:+.1f}, {:+.1f} on the "
          "other rows)",
          c.delta_bic, c.delta_bic_resolved);
  }
  if (!cannot_show.empty()) {
    const std::string_view needs = sc.needs.empty() ? e.excitation() : sc.needs;
    c.evidence = fmt::format("{}; this recording cannot show it: {} (it needs {})", e.summary(),
                             cannot_show, needs);
    hidden.push_back(fmt::format("{} (needs {})", c.effect, needs));
    return;
  }
  c.evidence = fmt::format("{}; screen chi2 = {:.1f} on {} dof (p = {:.2g})", e.summary(), c.score,
                           c.dof, c.p_value);
  if (sc.surviving < x.o.absorbed)
    c.evidence += fmt::format(
        "; {:.1f} % of its signature is what the model's own parameters already do, the rest "
        "is significant here",
        100 * (1 - sc.surviving));
  if (c.refitted)
    c.evidence += fmt::format(
        "; refitted, it removes {:.1f} % of the weighted residual "
        "variance (dBIC {:+.1f})",
        100 * c.explained_fraction, c.delta_bic);
  if (c.refitted && c.unresolved_share > 0.005)
    c.evidence += fmt::format(
        ", {:.0f} % of it at the steps where the current or load jumps within a sample "
        "(dBIC {:+.1f} on the other rows)",
        100 * c.unresolved_share, c.delta_bic_resolved);
  if (c.refitted && e.needs_back_driven_power())
    c.evidence +=
        fmt::format(", dBIC {:+.1f} away from the power flow's switch", sc.delta_bic_off_switch);
  if (!where.empty()) c.evidence += "; " + where;
}

// The channel with the most excess residual, and whether it carries the residual alone: most of
// the excess, mostly as 1 s means (a slow step or ramp), and large enough to be a fault of the
// sensor, at least half of one sample's noise (on 60 s of nominal sine-constant-low the base
// model's nut temperature drifts from the stand's by 16 mK RMS, a sixth of the thermocouple's
// 0.1 K, and was called a sensor fault).
struct LeadChannel {
  std::optional<ChannelExcess> lead;
  double total_excess = 0;
  bool alone = false;
};
LeadChannel lead_channel(const Context& x, const Comparison& comparison) {
  LeadChannel out;
  for (const ChannelExcess& c : channel_excess(x.f0)) {
    out.total_excess += c.excess;
    if (!out.lead || c.excess > out.lead->excess) out.lead = c;
  }
  out.alone =
      out.lead && out.total_excess > 0.01 * x.n && out.lead->excess > 0.9 * out.total_excess &&
      out.lead->trend_share > 0.5 &&
      rmse_of(comparison, out.lead->channel) >= 0.5 * sample_noise(x.recordings, out.lead->channel);
  return out;
}

// Whether the best confirmed candidate accounts for the lead channel's step or ramp: when its
// own cost drop is more than half of that channel's excess; or when it is a mechanical effect
// and the model refitted with it (the thermal model held at its values) takes more than half of
// that excess away (the ramp is then the heat of a dissipation the speed rows see too, the nut
// warming under a hidden friction, not a lone sensor's); or when it is a thermal effect that
// removes most of what the model's own thermal parameters, refitted alike, leave of that
// channel's excess, and more than a step or ramp of that sensor would (sensor_fault_fit,
// refitted alike). A thermal effect's refit frees the thermal resistances, which can bend a
// thermometer's prediction to a broken sensor: through a warm-up whose load steps a drifting
// RTD is taken in part by the temperature coefficient (60 % of what the thermal refit leaves,
// in Explain.AWarmUpWithALoadStepShowsTheWindingTemperatureCoefficient), and the drift itself
// takes more.
struct LeadAccount {
  bool explains = false;
  bool thermal_structure = false;
  double left_with = INFINITY, left_without = INFINITY;  // of the lead channel's excess
  double effect_gain = 0;                                // cost the thermal effect takes of it
  SensorFaultFit fault;                                  // the competing sensor fault
};
LeadAccount account_for_lead(const Context& x, const LeadChannel& l, const Screened& refit_of,
                             RefitsWithout& without) {
  const CandidateEffect& best = refit_of.c;
  LeadAccount a;
  if (!l.lead) return a;
  const ChannelExcess& lead = *l.lead;
  const auto left_by = [&](const std::vector<ChannelExcess>& excess) -> double {
    for (const ChannelExcess& ce : excess)
      if (ce.channel == lead.channel) return ce.excess;
    return INFINITY;
  };
  const std::vector<std::string>& group = refit_group(best.effect);
  const bool heat_of_the_mechanics =
      &group == &kMechanicalGroup && left_by(refit_of.excess_with) < 0.5 * lead.excess;
  if (l.alone && &group == &kThermalGroup) {
    a.left_with = left_by(refit_of.excess_with);
    a.left_without = left_by(channel_excess(without.fit(kThermalGroup)));
    a.effect_gain = 0.5 * (a.left_without - a.left_with);
    a.fault = sensor_fault_fit(x.model, without.result(kThermalGroup).model, x.recordings,
                               refit_options(x.o, x.model, kThermalGroup, {}), kThermalGroup,
                               lead.channel);
    a.thermal_structure = a.left_with < 0.5 * a.left_without && a.effect_gain > a.fault.gain;
  }
  a.explains = best.explained_fraction * x.f0.cost * 2.0 > 0.5 * lead.excess ||
               heat_of_the_mechanics || a.thermal_structure;
  return a;
}

// A named effect mostly absorbed by the model's own parameters is told from another refitted
// candidate whose screen is significant only on the few rows where the two differ: under a
// constant load reversing with a triangle's speed, Coulomb friction (99.7 % absorbed) was named
// where Stribeck friction was in the truth (60 s, ΔBIC +127 against +74 on the resolved rows).
std::string look_alike_caution(const Context& x, const Screened& named,
                               const std::vector<Screened>& screened) {
  if (!(named.surviving < x.o.absorbed)) return "";
  for (const Screened& sc : screened) {
    const CandidateEffect& o = sc.c;
    if (&sc == &named || sc.kinematic || !o.refitted || o.p_value > x.o.p_screen) continue;
    return fmt::format(
        " Caution: {:.1f} % of {}'s signature is what the model's own parameters already do, so "
        "this recording tells it from {} (screen chi2 = {:.1f}, refitted dBIC {:+.1f} on the "
        "resolved rows) only on the few rows where the two differ: {} needs {}; {} needs {}.",
        100 * (1 - named.surviving), named.c.effect, o.effect, o.score, o.delta_bic_resolved,
        named.c.effect, find_effect(named.c.effect).excitation(), o.effect,
        find_effect(o.effect).excitation());
  }
  return "";
}

// A named effect acting only while the load back-drives the screw (efficiency asymmetry) whose
// refit gains nothing away from the power flow's switch (off_switch_rows) rests on the switch
// alone. With the torque constant free, a back-driven efficiency of its own is a change of K_t
// and the efficiency everywhere else in the mechanics (K_t' = K_t sqrt(eta_d / eta_b),
// eta' = sqrt(eta_d eta_b); with K_t held the lead takes it, l' = l sqrt(eta_b / eta_d)), so
// such a name holds only if the rig's switch is the model's: a sharper switch with nothing
// hidden (the foreign stand) gains at the same rows.
std::string switch_caution(const Context& x, const Screened& named) {
  if (!find_effect(named.c.effect).needs_back_driven_power() ||
      named.delta_bic_off_switch > x.o.min_delta_bic)
    return "";
  return fmt::format(
      " Caution: away from the power flow's switch (|P| >= {:.0f} W, and the temperatures) its "
      "refit gains dBIC {:+.1f}, so the name rests on the switch alone, where a switch sharper or "
      "placed otherwise than the model's (doc/model.md) gains as well: with the torque constant "
      "or the screw lead free the mechanics cannot tell the two apart elsewhere. Record the "
      "temperatures, or hold the datasheet's torque constant and lead (identify --fix, explain "
      "--fix), and ask again.",
      kPowerFlowSaturated * x.model.power_flow_width(), named.delta_bic_off_switch);
}

// 3. The verdict naming c, with the cautions this recording calls for: inputs that jump within a
// sample, a slow speed rate (except for a candidate tested on the kinematic parity), and a
// runner-up whose signature this recording cannot tell from c's.
std::string named_verdict(const Context& x, const Screened& refit_of, const LeadChannel& l,
                          const LeadAccount& a, const std::vector<Screened>& screened) {
  const CandidateEffect& c = refit_of.c;
  std::string v = fmt::format("{} is missing: {}", c.effect, c.evidence);
  if (a.thermal_structure)
    v += fmt::format(
        "; of the slow misfit of {} that the model's own thermal parameters leave when "
        "refitted, it removes {:.0f} % (cost {:.1f}), more than a step or ramp of that sensor "
        "would ({:.1f}): that is physics, not a sensor's drift",
        l.lead->channel, 100 * (1 - a.left_with / a.left_without), a.effect_gain, a.fault.gain);
  v += ".";
  for (const std::string& w : input_resolution_warnings(x.recordings))
    v += fmt::format(" Caution: {}.", w);
  const double rate = slowest_speed_rate(x.recordings);
  if (rate < x.o.reliable_rate_hz && !refit_of.kinematic)
    v += fmt::format(
        " Caution: at {:.0f} Hz the one-step predictions leave misfits that a refitted effect "
        "absorbs (on one of eight nominal 1 kHz spring-load recordings efficiency asymmetry was "
        "named at dBIC +221): treat this as a candidate to test on a recording at {:.0f} Hz or "
        "faster.",
        rate, x.o.reliable_rate_hz);
  if (screened.size() > 1 && screened[0].basis.size() && screened[1].basis.size()) {
    const double cc = canonical_correlation(screened[0].basis, screened[1].basis);
    const std::string& other = screened[1].c.effect;
    if (cc > x.o.parallel)
      v += fmt::format(
          " But this recording cannot tell it from {} (their signatures correlate at {:.3f}): "
          "{} needs {}; {} needs {}.",
          other, cc, c.effect, find_effect(c.effect).excitation(), other,
          find_effect(other).excitation());
  }
  v += look_alike_caution(x, refit_of, screened);
  v += switch_caution(x, refit_of);
  for (const Screened& sc : screened)
    if (!sc.cannot_show.empty() && sc.basis.size() && refit_of.basis.size()) {
      const double cc = canonical_correlation(refit_of.basis, sc.basis);
      if (cc > x.o.resembles)
        v += fmt::format(
            " Caution: this recording cannot show {}: {}; its signature here correlates at {:.2f} "
            "with that of {}, so what is named {} may be a missing {}, which needs {}.",
            sc.c.effect, sc.cannot_show, cc, c.effect, c.effect, sc.c.effect,
            find_effect(sc.c.effect).excitation());
    }
  return v;
}

// The verdict when one sensor carries the residual alone and no effect accounts for it.
std::string sensor_fault_verdict(const LeadChannel& l, const CandidateEffect* best,
                                 const LeadAccount& a) {
  const ChannelExcess& lead = *l.lead;
  std::string v = fmt::format(
      "No catalog effect explains the residual; {:.0f} % of its excess is in {} alone, as a slow "
      "step or ramp ({:.0f} % of it in 1 s means) that no other channel shows: that looks like a "
      "sensor fault on {}, not missing physics. Check the sensor before changing the model.",
      100 * lead.excess / l.total_excess, lead.channel, 100 * lead.trend_share, lead.channel);
  if (best && a.fault.gain > 0)
    v += fmt::format(
        " {} refitted takes part of it (cost {:.1f}), but a {} of {} from {:.1f} s, with the "
        "thermal model refitted alongside, takes more ({:.1f}).",
        best->effect, a.effect_gain, a.fault.ramp ? "ramp" : "step", lead.channel, a.fault.onset_s,
        a.fault.gain);
  return v;
}

// The verdict when nothing is named: the best candidate's figures, why it falls short, and the
// effects this recording could not show.
std::string nothing_missing_verdict(const Context& x, const std::vector<CandidateEffect>& cands,
                                    const std::vector<std::string>& hidden) {
  std::string v = "No catalog effect explains a significant part of the residual";
  if (!cands.empty()) {
    const CandidateEffect& c = cands[0];
    v += fmt::format(" (the best, {}, {})", c.effect,
                     c.refitted ? fmt::format("dBIC {:+.1f}", c.delta_bic)
                                : fmt::format("screen p = {:.2g}", c.p_value));
    if (c.refitted && c.delta_bic > x.o.min_delta_bic &&
        c.explained_fraction < x.o.min_explained_fraction)
      v += fmt::format(
          "; it removes only {:.3f} % of the residual variance, less than the {:.3f} % a named "
          "effect must (a misfit that small is what the one-step formulation leaves on nominal "
          "recordings this long)",
          100 * c.explained_fraction, 100 * x.o.min_explained_fraction);
  }
  v += ": the model is complete for this recording, or what is missing is not in the "
       "catalog.";
  const auto at_steps = std::find_if(cands.begin(), cands.end(), [&](const CandidateEffect& c) {
    return confirmed_by_refit(c, x.o) && !confirmed_on_resolved_rows(c, x.o);
  });
  if (at_steps != cands.end())
    v += fmt::format(
        " {}'s gain (dBIC {:+.1f}) is at the steps where the current or load jumps within a "
        "sample, which the one-step prediction does not resolve ({:+.1f} on the other rows): "
        "test it on a recording whose load does not jump (a spring load, or a sine "
        "profile); recording faster did not remove this misfit at 6 or 12 kHz.",
        at_steps->effect, at_steps->delta_bic, at_steps->delta_bic_resolved);
  if (!hidden.empty())
    v += fmt::format(" This recording could not show {}.", fmt::join(hidden, "; "));
  return v;
}

// The dictionary of torque shapes (misfit_shapes.h) against the model's own sensitivities.
std::vector<MisfitShape> misfit_shapes_of(const Context& x) {
  const ModelFit f =
      evaluate_model_fit(x.model, x.recordings,
                         base_columns(x.model, x.f0, x.o.identification.fixed), x.o.identification);
  const double rate = slowest_speed_rate(x.recordings);
  if (!(rate > 0)) return {};
  return screen_misfit_shapes(f, x.f, x.model.parameter("inertia_kg_m2"), 1.0 / rate);
}

// The significant shapes in words (at most two), for a verdict that names no catalog effect.
std::string misfit_words(const Context& x, const std::vector<MisfitShape>& shapes) {
  std::vector<std::string> said;
  for (const MisfitShape& m : shapes) {
    if (m.p_value > x.o.p_screen || said.size() == 2) break;
    if (m.friction_like)
      said.push_back(fmt::format(
          "{}, {} ({:.3g} N m at its unit, chi2 = {:.1f})", m.words,
          m.amplitude_Nm > 0 ? "which the model lacks" : "of which the model has too much",
          std::abs(m.amplitude_Nm), m.score));
    else
      said.push_back(
          fmt::format("{} ({:+.3g} N m at its unit against positive rotation, chi2 "
                      "= {:.1f})",
                      m.words, m.amplitude_Nm, m.score));
  }
  if (said.empty()) return "";
  return fmt::format(
      " Where the model misfits, as a torque on the shaft, the speed residual looks "
      "most like {}.",
      fmt::join(said, "; then "));
}

// An effect acting at low speed only (Stribeck friction) is named only where the residual within
// its band looks like friction (friction_signature.h): a misfit of the power flow's switch near
// the reversals is absorbed by its refit as well (on the foreign stand with a sharp switch,
// +642 dBIC on 10 s of a nominal spring-load recording), but is not friction-like in every
// quadrant of speed and power (there it was anti-friction in all four).
struct Refusal {
  std::string effect, evidence, verdict;
};
std::optional<Refusal> low_speed_refusal(const Context& x, const Screened& sc) {
  const Effect& e = find_effect(sc.c.effect);
  if (!e.acts_at_low_speed_only() || sc.shape.empty()) return std::nullopt;
  const FrictionSignature s = low_speed_friction_signature(x.f0, 2.0 * sc.shape[0], x.f);
  if (s.holds()) return std::nullopt;
  const FrictionQuadrant& q = s.most_contrary();
  const auto power = [](int sign) {
    return sign > 0 ? "the motor drives the load" : "the load back-drives the motor";
  };
  std::string evidence = fmt::format(
      "; its signature does not hold: below {:.1f} rad/s the speed residual is friction-like at "
      "z = {:+.1f} as a whole but {:+.1f} where the speed is {} and {}",
      s.band_rad_s, s.z_all, q.z, q.speed_sign > 0 ? "positive" : "negative", power(q.power_sign));
  std::string by_quadrant;
  for (const FrictionQuadrant& fq : s.quadrants)
    by_quadrant +=
        fmt::format("{}omega {} 0 while {}: z = {:+.1f} ({} rows)", by_quadrant.empty() ? "" : "; ",
                    fq.speed_sign > 0 ? ">" : "<", power(fq.power_sign), fq.z, fq.rows);
  return Refusal{
      sc.c.effect, evidence,
      fmt::format(
          "The base model misfits near the speed reversals (|omega| < {:.1f} rad/s), and no "
          "catalog "
          "effect explains it. {}'s refit absorbs the misfit (dBIC {:+.1f}), but missing friction "
          "would leave the speed residual friction-like (z > 0) in every quadrant of speed and "
          "power, and here it is not: {}. Near the reversals the power flow's switch between "
          "driving and back-driven (its sharpness, where it sits: doc/model.md) and how the "
          "current "
          "moves between samples shape the residual as well; look there before adding friction.",
          s.band_rad_s, sc.c.effect, sc.c.delta_bic, by_quadrant)};
}

// An effect whose torque is as large where the motor turns fast (EffectTraits::acts_where_fast:
// a spall's drag at fixed rotor angles) is named only when its refit gains outside the slowest
// quarter of the speed rows too. On a periodic profile the reversals come back at the same rotor
// angles, so a spall's pulses placed there absorb a friction that acts at low speed alone, and
// the gain carries over to held-out spans, each of which reverses there alike: hidden Stribeck
// friction on the foreign stand was named a spall in 11 of 27 sine recordings, held out +22 to
// +45 %, its refit gaining dBIC -11 outside the slowest quarter (a spall in the truth on our own
// stand is named, and gains there).
std::optional<Refusal> at_speed_refusal(const Context& x, const Screened& sc) {
  if (!find_effect(sc.c.effect).traits().acts_where_fast ||
      sc.delta_bic_at_speed > x.o.min_delta_bic || sc.slow_speed_rad_s <= 0)
    return std::nullopt;
  return Refusal{
      sc.c.effect,
      fmt::format("; its signature does not hold: on the rows faster than "
                  "{:.1f} rad/s (all but the slowest quarter) its refit gains dBIC {:+.1f}",
                  sc.slow_speed_rad_s, sc.delta_bic_at_speed),
      fmt::format(
          "The base model misfits where the rod moves slowly, and no catalog effect explains it. "
          "{}'s refit absorbs the misfit (dBIC {:+.1f}), but it acts where the motor turns fast "
          "as much as where it turns slowly, and on the rows faster than {:.1f} rad/s (all but "
          "the slowest quarter) it gains dBIC {:+.1f}: what it takes up acts at low speed, near "
          "the reversals (friction there, or the power flow's switch between driving and "
          "back-driven: doc/model.md).",
          sc.c.effect, sc.c.delta_bic, sc.slow_speed_rad_s, sc.delta_bic_at_speed)};
}

// The physical signature of the effect where it acts (low_speed_refusal, at_speed_refusal).
std::optional<Refusal> signature_refusal(const Context& x, const Screened& sc) {
  if (std::optional<Refusal> r = low_speed_refusal(x, sc)) return r;
  return at_speed_refusal(x, sc);
}

// An effect is named only when its gain carries over to data its refit did not see
// (held_out_prediction.h): refitted on all time spans of the recording but one, it predicts the
// span held out better than the model refitted without it, in the median over the spans. The whole
// recording's dBIC rewards any candidate that absorbs a structural misfit or the noise where it
// is fitted.
std::optional<Refusal> held_out_refusal(const Context& x, Screened& sc) {
  const Effect& e = find_effect(sc.c.effect);
  const std::vector<std::string>& group = refit_group(sc.c.effect);
  const bool thermal = &group == &kThermalGroup;
  const EmaModel with = with_shape(x.model, e, sc.shape);
  const IdentificationOptions without_fit = refit_options(x.o, x.model, group, {});
  HeldOutOptions ho = x.o.held_out;
  if (e.traits().depends_on_rotor_angle) ho.horizon_s = 0;
  const HeldOutPrediction h = held_out_prediction(
      x.model, &without_fit, with, refit_options(x.o, with, group, free_of(e)), x.recordings,
      thermal ? std::vector<std::string>{"temp_nut", "temp_motor"}
              : std::vector<std::string>{"velocity"},
      ho);
  if (!h.is_usable()) return std::nullopt;
  std::vector<std::string> folds;
  for (const HeldOutFold& fold : h.folds) {
    sc.c.held_out_gains.push_back(fold.gain());
    folds.push_back(
        fmt::format("{:+.1f} % on {:.1f}-{:.1f} s", 100 * fold.gain(), fold.from_s, fold.to_s));
  }
  const std::string predicted = thermal            ? "temperatures"
                                : ho.horizon_s > 0 ? fmt::format("speed over {:g} s", ho.horizon_s)
                                                   : std::string("speed one step ahead");
  const std::string evidence = fmt::format(
      "; refitted on all but one of {} time spans, it predicts the span held out ({}) {:.1f} % "
      "{} in squared error, the median over the spans ({})",
      h.folds.size(), predicted, 100 * std::abs(h.gain()), h.gain() > 0 ? "better" : "worse",
      fmt::join(folds, ", "));
  if (h.improves(x.o.min_held_out_gain)) {
    sc.c.evidence += evidence;
    return std::nullopt;
  }
  return Refusal{
      sc.c.effect, evidence,
      fmt::format(
          "The base model misfits, and no catalog effect explains it on data its refit did not "
          "see. {}'s refit gains over the whole recording (dBIC {:+.1f}), but refitted on all "
          "but one of {} time spans it predicts the span held out ({}) no better than the model "
          "without it ({:+.1f} % of the squared error, the median over the spans: {}): its gain is "
          "the "
          "model's own misfit, or the noise, taken up where it was fitted.",
          sc.c.effect, sc.c.delta_bic, h.folds.size(), predicted, 100 * h.gain(),
          fmt::join(folds, ", "))};
}

// Two confirmed candidates this recording cannot tell apart: refitted together (from the same
// start, each at its refit's shape), neither gains dBIC above min_delta_bic over the other refitted
// alone. On the foreign stand's spring-load sine (20 s) Coulomb friction, Stribeck friction and
// churning drag each absorb the others with the viscous friction and the efficiency refitted (the
// friction curve's shape over the speeds a sine visits), and which one explain named followed the
// noise: hidden Stribeck friction was named churning drag in 9 of 27 cases, hidden Coulomb friction
// in 3.
struct LookAlike {
  std::string effect;
  double gain_of_named = 0, gain_of_other = 0;  // dBIC of each given the other
};
std::optional<LookAlike> look_alike(const Context& x, const Screened& named,
                                    const Screened& other) {
  if (&named == &other || other.kinematic || named.kinematic || !other.c.refitted ||
      !confirmed_on_resolved_rows(other.c, x.o) ||
      domain_of(named.c.effect) != domain_of(other.c.effect))
    return std::nullopt;
  const Effect& a = find_effect(named.c.effect);
  const Effect& b = find_effect(other.c.effect);
  const EmaModel both = with_shape(with_shape(x.model, a, named.shape), b, other.shape);
  std::vector<std::string> own = free_of(a);
  for (const std::string& p : free_of(b)) own.push_back(p);
  const IdentificationResult r = identify_parameters(
      both, x.recordings, refit_options(x.o, both, refit_group(named.c.effect), own));
  const double both_cost = r.summary.final_cost;
  LookAlike out{other.c.effect, delta_bic_of(x, other.cost_with - both_cost, named.c.dof),
                delta_bic_of(x, named.cost_with - both_cost, other.c.dof)};
  if (out.gain_of_named > x.o.min_delta_bic || out.gain_of_other > x.o.min_delta_bic)
    return std::nullopt;
  return out;
}

// What this recording's data call for, whatever the verdict: inputs that jump within a sample, a
// slow rate, a speed derived from the rod, the effects it cannot show.
std::vector<std::string> data_cautions(const Context& x, const std::vector<std::string>& hidden) {
  std::vector<std::string> out;
  for (const std::string& w : input_resolution_warnings(x.recordings)) out.push_back(w + ".");
  const double rate = slowest_speed_rate(x.recordings);
  if (rate < x.o.reliable_rate_hz)
    out.push_back(fmt::format(
        "At {:.0f} Hz the one-step predictions leave misfits that a refitted effect absorbs; "
        "a named effect is a candidate to test on a recording at {:.0f} Hz or faster.",
        rate, x.o.reliable_rate_hz));
  for (std::size_t k = 0; k < x.recordings.size(); ++k)
    if (const std::optional<double> f = constant_load_N(x.recordings[k]))
      out.push_back(fmt::format(
          "Recording {}: the load is a constant {:.4g} N (no load cell: a constant or metadata "
          "value): the model takes it as exact, and the real load's variation is misfit.",
          k + 1, *f));
  if (x.model.models_the_load())
    out.push_back(fmt::format(
        "The load is estimated by the model's {} ({}, identified with the model): a missing "
        "effect that varies as that load can is already taken as load.",
        load_effect_of(x.model)->name(), load_effect_of(x.model)->summary()));
  if (const std::string from = velocity_derived_from(x.recordings); !from.empty())
    out.push_back(
        fmt::format("The speed was derived from the rod ({}), not measured: the model's "
                    "speed rows restate the position, and play cannot show.",
                    from));
  if (!hidden.empty())
    out.push_back(fmt::format("This recording cannot show {}; \"none\" says nothing about them.",
                              fmt::join(hidden, ", ")));
  return out;
}

// The first candidate, in naming order (confirm_leaders), confirmed on the resolved rows whose
// physical signature holds where it acts and whose gain holds on held-out spans (the first
// ExplainOptions::held_out_tests of them are tested), and the candidates refused on the way.
struct Naming {
  const Screened* best = nullptr;
  std::vector<Refusal> refused;
};
Naming first_named(const Context& x, std::vector<Screened>& screened) {
  Naming out;
  int held_out_tests = 0;
  for (Screened& sc : screened) {
    if (!confirmed_on_resolved_rows(sc.c, x.o)) continue;
    std::optional<Refusal> r = signature_refusal(x, sc);
    if (!r && !sc.kinematic && held_out_tests < x.o.held_out_tests) {
      ++held_out_tests;
      r = held_out_refusal(x, sc);
    } else if (!r && !sc.kinematic && x.o.held_out_tests > 0) {
      r = Refusal{sc.c.effect,
                  "; not named: only the first candidates are tested on held-out spans",
                  fmt::format("No catalog effect's gain holds on held-out spans; {} was not "
                              "tested (ExplainOptions::held_out_tests).",
                              sc.c.effect)};
    }
    if (!r) {
      out.best = &sc;
      return out;
    }
    out.refused.push_back(std::move(*r));
  }
  return out;
}

// The look-alikes of the named effect (look_alike), into the explanation and its verdict.
void add_look_alikes(const Context& x, const Screened& best, const std::vector<Screened>& screened,
                     Explanation& out) {
  for (const Screened& sc : screened)
    if (const std::optional<LookAlike> l = look_alike(x, best, sc)) {
      out.look_alikes.push_back(l->effect);
      out.verdict += fmt::format(
          " This recording cannot tell it from {}: refitted together, {} gains dBIC {:+.1f} "
          "over {} alone and {} gains {:+.1f} over {} alone, so what is missing may be {} "
          "(which needs {}).",
          l->effect, best.c.effect, l->gain_of_named, l->effect, l->effect, l->gain_of_other,
          best.c.effect, l->effect, find_effect(l->effect).excitation());
    }
}

// The verdict: a candidate the recording cannot show is never named (it is either not refitted,
// or an absorbed candidate its refit did not confirm); a residual that sits in one channel as a
// step or ramp is a sensor fault unless the best effect accounts for it.
void conclude(const Context& x, const std::vector<Screened>& screened, const Naming& naming,
              double base_gain, RefitsWithout& without, const std::vector<std::string>& hidden,
              Explanation& out) {
  const LeadChannel lead = lead_channel(x, out.comparison);
  const Screened* best = naming.best;
  const LeadAccount account = best ? account_for_lead(x, lead, *best, without) : LeadAccount{};
  if (best && (!lead.alone || account.explains)) {
    out.kind = VerdictKind::effect_missing;
    out.missing_effect = best->c.effect;
    out.verdict = named_verdict(x, *best, lead, account, screened);
    add_look_alikes(x, *best, screened, out);
  } else if (base_gain > 0.3) {
    out.kind = VerdictKind::model_off;
    out.verdict = fmt::format(
        "The model's own parameters do not fit this recording: refitting the torque constant, "
        "inertia, efficiency and viscous friction alone removes {:.0f} % of the speed and position "
        "residual. Identify the model on it first (emadiag identify), then ask again: no missing "
        "effect can be judged against a model that is off.",
        100 * base_gain);
  } else if (!naming.refused.empty() && !lead.alone) {
    out.kind = VerdictKind::misfit_unexplained;
    out.verdict = naming.refused.front().verdict;
    for (std::size_t k = 1; k < naming.refused.size(); ++k)
      out.verdict += fmt::format(" Nor {}: its refit gains too{}.", naming.refused[k].effect,
                                 naming.refused[k].evidence);
    out.verdict += misfit_words(x, out.misfit_shapes);
  } else if (lead.alone) {
    out.kind = VerdictKind::sensor_fault;
    out.sensor_fault_channel = lead.lead->channel;
    out.verdict = sensor_fault_verdict(lead, best ? &best->c : nullptr, account);
  } else {
    out.kind = VerdictKind::nothing_missing;
    out.verdict =
        nothing_missing_verdict(x, out.candidates, hidden) + misfit_words(x, out.misfit_shapes);
  }
}

}  // namespace

std::string_view to_string(VerdictKind kind) {
  switch (kind) {
    case VerdictKind::effect_missing:
      return "effect_missing";
    case VerdictKind::sensor_fault:
      return "sensor_fault";
    case VerdictKind::model_off:
      return "model_off";
    case VerdictKind::misfit_unexplained:
      return "misfit_unexplained";
    case VerdictKind::nothing_missing:
      return "nothing_missing";
  }
  return "unknown";
}

bool may_name_as_missing(const EmaModel& m, const Effect& e) {
  return !m.has_effect(e.name()) && !e.traits().models_the_load &&
         !e.traits().shapes_the_base_model;
}

void check_candidate(const EmaModel& m, const std::string& name) {
  const Effect* e = nullptr;
  try {
    e = &find_effect(name);
  } catch (const InputError& error) {
    throw InputError(fmt::format("candidate {}: {}", name, error.what()));
  }
  if (!may_name_as_missing(m, *e))
    throw InputError(fmt::format(
        "candidate {}: the model has it already, or explain never names it (it models the "
        "load, or is a structural choice of the base model: doc/model.md)",
        name));
}

Explanation explain_residual(const EmaModel& model, const std::vector<Recording>& recordings,
                             const ExplainOptions& o) {
  for (const std::string& name : o.candidates) check_candidate(model, name);
  Explanation out;
  CompareOptions co;
  co.identification = o.identification;
  out.comparison = compare_model(model, recordings, co);
  const ModelFit& f0 = out.comparison.fit;
  out.effective_fraction = effective_sample_fraction(lag1(f0));
  const Context x{
      model, recordings, o, f0, out.effective_fraction, static_cast<double>(f0.r.size())};

  std::vector<Screened> screened = screen_candidates(x);
  out.misfit_shapes = misfit_shapes_of(x);
  RefitsWithout without(x);
  // the rows where a refit's gain may be an artefact of the sampling (the same rows in every fit)
  const std::vector<Eigen::Index> unresolved_at = unresolved_rows(f0, recordings);
  const double base_gain = base_refit_gain(x, without, unresolved_at);
  confirm_leaders(x, screened, without, unresolved_at);
  const std::string where = regime_evidence(out.comparison);
  std::vector<std::string> hidden;  // candidates this recording cannot show
  for (Screened& sc : screened) describe(x, sc, where, hidden);

  Naming naming = first_named(x, screened);
  for (const Screened& sc : screened) out.candidates.push_back(sc.c);
  for (const Refusal& r : naming.refused) {
    for (CandidateEffect& c : out.candidates)
      if (c.effect == r.effect) c.evidence += r.evidence;
    // the evidence continues a candidate's: "; its signature ..."
    out.refused.push_back(
        {r.effect, r.evidence.rfind("; ", 0) == 0 ? r.evidence.substr(2) : r.evidence});
  }
  conclude(x, screened, naming, base_gain, without, hidden, out);
  out.cautions = data_cautions(x, hidden);
  return out;
}

}  // namespace emadiag
