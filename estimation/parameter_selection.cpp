#include "estimation/parameter_selection.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "estimation/ema_output_error.h"
#include "lib/numerics/determined_inverse.h"

namespace emadiag::detail {

// Which parameters are fitted: all but the fixed ones, those the recordings cannot inform (no
// temperatures, no position) and shape parameters; with a warning for each held automatically.
std::vector<int> free_parameters(const EmaModel& start, const std::vector<Series>& data,
                                 const IdentificationOptions& options,
                                 std::vector<std::string>& warnings) {
  const bool thermal =
      std::all_of(data.begin(), data.end(), [](const Series& s) { return s.has_thermal; });
  const bool kinematic =
      std::any_of(data.begin(), data.end(), [](const Series& s) { return s.has_x; });
  const bool parity =
      std::all_of(data.begin(), data.end(), [](const Series& s) { return s.has_x; });
  const ParameterSet& ps = start.parameters();
  std::vector<int> free;
  for (const std::string& name : options.fixed) ps.index(name);  // unknown names fail here
  for (std::size_t j = 0; j < ps.size(); ++j) {
    const Parameter& p = ps.all()[j];
    const std::string& name = p.name;
    bool fix = std::count(options.fixed.begin(), options.fixed.end(), name) > 0;
    if (!thermal && p.is_thermal() && !fix) {
      warnings.push_back(
          fmt::format("{} held fixed: the recording has no temperature channels", name));
      fix = true;
    }
    if (!kinematic && name == "screw_lead_m" && !fix) {
      warnings.push_back("screw_lead_m held fixed: the recording has no position channel");
      fix = true;
    }
    if (p.spec.role == ParameterRole::kinematic_play) {
      // estimated after the fit, on the kinematic parity (identify_kinematic_play)
      if (!fix && !parity)
        warnings.push_back(
            fmt::format("{} held fixed: the kinematic parity that estimates it needs position "
                        "and velocity in every recording",
                        name));
      fix = true;
    } else if (p.spec.role == ParameterRole::kinematic_flank) {
      fix = true;  // decided with the play on the kinematic parity
    } else if (p.is_shape() && !p.spec.fitted_by_identification) {
      if (!fix)
        warnings.push_back(fmt::format("{} held fixed: a shape parameter, not fitted here", name));
      fix = true;
    }
    if (!fix) free.push_back(static_cast<int>(j));
  }
  return free;
}

// The start vector and bounds: free parameters, then each thermal recording's initial temperatures.
void start_and_bounds(const EmaModel& start, const std::vector<Series>& data,
                      const std::vector<int>& free, Eigen::VectorXd& q0, Eigen::VectorXd& lo,
                      Eigen::VectorXd& hi, std::vector<std::string>& names) {
  const ParameterSet& ps = start.parameters();
  const auto thermal =
      std::count_if(data.begin(), data.end(), [](const Series& s) { return s.has_thermal; });
  const auto np = static_cast<Eigen::Index>(free.size() + 2 * static_cast<std::size_t>(thermal));
  q0.resize(np), lo.resize(np), hi.resize(np);
  for (std::size_t j = 0; j < free.size(); ++j) {
    const Parameter& p = ps.all()[static_cast<std::size_t>(free[j])];
    q0[static_cast<Eigen::Index>(j)] = p.value;
    lo[static_cast<Eigen::Index>(j)] = p.min;
    hi[static_cast<Eigen::Index>(j)] = p.max;
    names.push_back(p.name);
  }
  std::size_t t = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (!data[k].has_thermal) continue;
    const Eigen::Index at = static_cast<Eigen::Index>(free.size() + 2 * t++);
    q0[at] = data[k].tw.front();
    q0[at + 1] = data[k].tn.front();
    lo[at] = lo[at + 1] = 200.0;
    hi[at] = hi[at + 1] = 400.0;
    names.push_back(fmt::format("initial_winding_temperature_K[{}]", k + 1));
    names.push_back(fmt::format("initial_nut_temperature_K[{}]", k + 1));
  }
}

namespace {

// The free parameter (an index into `active`, below `parameters`) whose standard error, from
// the inverse `cov` of J'J on the active columns, is the largest multiple of its scale; and that
// multiple.
std::pair<std::size_t, double> least_determined(const Eigen::MatrixXd& cov,
                                                const std::vector<int>& active,
                                                const Eigen::VectorXd& scale, int parameters) {
  std::pair<std::size_t, double> worst{0, -1.0};
  for (std::size_t a = 0; a < active.size(); ++a) {
    if (active[a] >= parameters) continue;  // the nuisance initial temperatures are never held
    const auto i = static_cast<Eigen::Index>(a);
    const double ratio = std::sqrt(std::max(cov(i, i), 0.0)) / scale[active[a]];
    if (ratio > worst.second) worst = {a, ratio};
  }
  return worst;
}

// The warning for a parameter held as undetermined: the error it would have had, and the active
// column it is most correlated with when beyond max_correlation.
std::string held_warning(const Parameter& p, double standard_error, const Eigen::MatrixXd& cov,
                         std::size_t a, const std::vector<std::string>& names,
                         const std::vector<int>& active, double max_correlation) {
  const auto i = static_cast<Eigen::Index>(a);
  std::string partner;
  double rho_max = max_correlation;
  for (std::size_t b = 0; b < active.size(); ++b) {
    const auto j = static_cast<Eigen::Index>(b);
    const double rho = cov(i, j) / (std::sqrt(cov(i, i)) * std::sqrt(cov(j, j)));
    if (b != a && std::abs(rho) > rho_max)
      rho_max = std::abs(rho),
      partner = fmt::format(", trading off against {} (rho = {:+.4f})",
                            names[static_cast<std::size_t>(active[b])], rho);
  }
  const std::string how = standard_error > 1e100 ? std::string("does not determine it at all")
                                                 : fmt::format("determines it only to +-{:.3g} {}",
                                                               standard_error, p.unit);
  return fmt::format(
      "{} held at its start {:g} {}: the recording {}{}; fix it from a datasheet, or record what "
      "informs it (--fit-undetermined fits it anyway)",
      p.name, p.value, p.unit, how, partner);
}

}  // namespace

// options.hold_undetermined: of `free`, the parameters the fit keeps, after holding those the
// recordings cannot determine at the start (IdentificationOptions), each with a warning.
std::vector<int> hold_undetermined(const EmaModel& start, const std::vector<Series>& data,
                                   const std::vector<int>& free,
                                   const IdentificationOptions& options,
                                   IdentificationResult& result) {
  if (!options.hold_undetermined || free.empty()) return free;
  const EmaOutputError problem(start, data, free, options);
  Eigen::VectorXd q0, lo, hi, r;
  std::vector<std::string> names;
  start_and_bounds(start, data, free, q0, lo, hi, names);
  Eigen::MatrixXd J;
  if (!problem.jacobian(q0, r, J) || !J.allFinite()) return free;  // the solve says why
  const Eigen::MatrixXd H = problem.normal_matrix(J);
  // A free parameter's scale: its start, or its typical magnitude when that is larger (a
  // friction added at 0 is judged on the catalog's 0.05 N m, not on nothing); an angle's (a
  // cogging phase, unit rad) is a radian, whatever its value: 0.05 rad is a determined phase.
  // The initial temperatures have none: they are never held.
  Eigen::VectorXd scale(static_cast<Eigen::Index>(free.size()));
  for (std::size_t j = 0; j < free.size(); ++j) {
    const Parameter& p = start.parameters().all()[static_cast<std::size_t>(free[j])];
    scale[static_cast<Eigen::Index>(j)] =
        std::max({std::abs(p.value), std::abs(p.typical), 1e-3 * (p.max - p.min),
                  p.unit == "rad" ? 1.0 : 0.0});
  }
  std::vector<int> active(static_cast<std::size_t>(q0.size()));
  std::iota(active.begin(), active.end(), 0);
  const int parameters = static_cast<int>(free.size());
  while (true) {
    const Eigen::MatrixXd cov = NormalizedGram(H(active, active)).covariance();
    const auto [a, ratio] = least_determined(cov, active, scale, parameters);
    if (!(ratio > options.max_prior_relative_stderr)) break;
    const Parameter& p = start.parameters().all()[static_cast<std::size_t>(free[active[a]])];
    result.warnings.push_back(
        held_warning(p, ratio * scale[active[a]], cov, a, names, active, options.max_correlation));
    result.held_undetermined.push_back(p.name);
    active.erase(active.begin() + static_cast<std::ptrdiff_t>(a));
  }
  std::vector<int> kept;
  for (int c : active)
    if (c < parameters) kept.push_back(free[static_cast<std::size_t>(c)]);
  return kept;
}

// Without a measured load the torque balance J omega' = K_t i - tau_screw(F) - tau_f holds for
// any common scale of K_t, J, the friction torques and the unmeasured load: the speed and position
// rows cannot tell the torque constant (only the nut's heating could, through the thermal
// parameters it trades with). Held at its start, with a note, when free and no recording has a
// load channel.
std::vector<int> hold_the_torque_scale(const EmaModel& start,
                                       const std::vector<Recording>& recordings,
                                       std::vector<int> free, IdentificationResult& result) {
  if (!start.models_the_load()) return free;
  for (const Recording& r : recordings)
    if (const RateGroup* g = r.group_of("velocity"); g && g->has("load")) return free;
  const auto it = std::find(free.begin(), free.end(), static_cast<int>(kTorqueConstant));
  if (it == free.end()) return free;
  const Parameter& p = start.parameters().all()[kTorqueConstant];
  result.warnings.push_back(fmt::format(
      "{} held at its start {:g} {}: without a measured load the torque balance holds for any "
      "common scale of the torque constant, the inertia, the friction and the unmeasured load, so "
      "the recordings fix only their ratios; fix it from the datasheet (--fix {}=VALUE), and the "
      "others are in its scale",
      p.name, p.value, p.unit, p.name));
  result.held_undetermined.push_back(p.name);
  free.erase(it);
  return free;
}

// An effect that acts only at the power flow's switch (power_flow_switch) is held, with a note,
// when the recordings cross the switch under load at fewer than 1 % of the samples: crossing it
// is either the load back-driving the screw (tau_s omega below -5 W, beyond the default switch)
// or a speed reversal under load (|tau_s omega| below kSwitchZone_W while |tau_s| is at least a
// tenth of its peak), where the torque across the switch, (1/eta - eta) tau_s, changes over with
// the switch's own width. A constant load opposing the motion crosses it that way at every
// reversal the samples resolve; one that reverses between two samples (a triangle) does not, and
// there the width trades with the efficiency and the fit wanders along that trade.
std::vector<int> hold_an_unexercised_switch(const EmaModel& start, const std::vector<Series>& data,
                                            std::vector<int> free, IdentificationResult& result) {
  // the power under which the widest switch the foreign rigs show (a tanh over 5 W) still changes
  constexpr double kSwitchZone_W = 20.0;
  const auto& effects = start.effects();
  if (std::none_of(effects.begin(), effects.end(),
                   [](const Effect* e) { return e->traits().acts_at_the_power_flow_switch; }))
    return free;  // nothing to hold: the share below is not needed
  const double r = start.rod_per_radian();
  double peak = 0;  // the largest |tau_s|
  for (const Series& s : data)
    for (std::size_t k = 0; k < s.w.size(); ++k) {
      const double theta = s.has_x ? s.x[k] / r : 0.0;
      peak = std::max(peak, std::abs(r * start.load_force(theta, s.w[k], s.f[k])));
    }
  std::size_t crossing = 0, samples = 0;
  for (const Series& s : data)
    for (std::size_t k = 0; k < s.w.size(); ++k, ++samples) {
      const double theta = s.has_x ? s.x[k] / r : 0.0;
      const double force = start.load_force(theta, s.w[k], s.f[k]);
      const double p = power_flow(r, force, s.w[k]);  // [W]
      crossing += p < -5.0 || (std::abs(p) < kSwitchZone_W && std::abs(r * force) >= 0.1 * peak);
    }
  const double share =
      samples > 0 ? static_cast<double>(crossing) / static_cast<double>(samples) : 0.0;
  if (share >= 0.01) return free;
  const ParameterSet& ps = start.parameters();
  for (const Effect* e : start.effects()) {
    if (!e->traits().acts_at_the_power_flow_switch) continue;
    for (const ParameterSpec& spec : e->parameters()) {
      const auto it = std::find(free.begin(), free.end(), static_cast<int>(ps.index(spec.name)));
      if (it == free.end()) continue;
      free.erase(it);
      result.held_undetermined.emplace_back(spec.name);
      result.warnings.push_back(fmt::format(
          "{} held at its start {:g} {}: the recording crosses the power flow's switch under "
          "load (the load back-driving the screw, or a speed reversal the samples resolve under "
          "load) at {:.2f} % of the samples (fewer than 1 %), so {} is not exercised; record "
          "an aiding load (a spring returning) or slower reversals to fit it",
          spec.name, ps.value(spec.name), spec.unit, 100.0 * share, e->name()));
    }
  }
  return free;
}

std::vector<int> hold_base_model_shapes(const EmaModel& start, std::vector<int> free,
                                        IdentificationResult& result) {
  const ParameterSet& ps = start.parameters();
  for (const Effect* e : start.effects()) {
    if (!e->traits().shapes_the_base_model) continue;
    for (const ParameterSpec& spec : e->parameters()) {
      const auto it = std::find(free.begin(), free.end(), static_cast<int>(ps.index(spec.name)));
      if (it == free.end() || !spec.fitted_by_identification) continue;
      free.erase(it);
      result.held_undetermined.emplace_back(spec.name);
    }
  }
  return free;
}

}  // namespace emadiag::detail
