#include "estimation/identifiability_report.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "estimation/kinematic_parity.h"
#include "estimation/row_influence.h"
#include "lib/numerics/noise_sigma.h"

namespace emadiag::detail {

// A well-determined estimate (small standard error) that a handful of rows carry: leaving out
// its 0.1 % most influential rows (1 to 50) moves it by more than 3 standard errors and by more
// than max_few_rows_shift of its value. The standard error assumes the model right at every row;
// at such rows it is usually not (inputs the samples do not resolve), so the estimate is less
// certain than it says. Only at a converged solution: the shifts are Newton steps from a minimum,
// and away from one the remaining gradient moves every estimate (a 12 s warm run with every
// thermal parameter free stops at the iteration limit, and all three mechanical estimates read as
// resting on 36 rows).
void flag_estimates_resting_on_few_rows(const EmaOutputError& problem, const std::vector<int>& free,
                                        const LeastSquaresSummary& s, double max_shift,
                                        std::vector<ParameterEstimate>& estimates) {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!s.converged() || s.standard_errors.size() == 0 || !problem.jacobian(s.parameters, r, J) ||
      !J.allFinite())
    return;
  const int k =
      std::clamp(static_cast<int>(std::lround(1e-3 * static_cast<double>(r.size()))), 1, 50);
  if (k >= r.size()) return;
  const FewRowsInfluence influence = influence_of_few_rows(J, r, problem.normal_matrix(J), k);
  std::vector<ResidualRow> rows;
  for (std::size_t f = 0; f < free.size(); ++f) {
    ParameterEstimate& e = estimates[static_cast<std::size_t>(free[f])];
    const double shift = influence.shift[static_cast<Eigen::Index>(f)];
    if (!e.flags.empty() || !(e.standard_error > 0.0) ||
        std::abs(shift) <= std::max(3.0 * e.standard_error, max_shift * std::abs(e.value)))
      continue;
    if (rows.empty()) rows = problem.row_info();
    const ResidualRow& first = rows[static_cast<std::size_t>(influence.first[f])];
    const std::string without =
        std::isfinite(shift)
            ? fmt::format("would move by {:+.1f} % ({:.0f} standard errors)",
                          100.0 * shift / std::abs(e.value), std::abs(shift) / e.standard_error)
            : std::string("would not be determined at all");
    e.flags.push_back(fmt::format(
        "rests on a few instants: without its {} most influential of {} rows (the first at "
        "{:.3f} s, {}) it {}, which its standard error does not show (the model misses there, "
        "e.g. inputs the samples do not resolve): record more excitation, or fix it from the "
        "datasheet",
        k, r.size(), first.time_s, first.channel, without));
  }
}

// An estimate whose information the input-noise compensation mostly cancels. The compensated
// fit's curvature is J'J + T, T the term's (negative) Gauss-Newton Hessian: the part of J'J that
// the current's and load's noise makes. Where T takes a large share of a parameter's curvature,
// the data inform it mainly through that noise: its value then depends on how well the noise
// levels are known, and the fits scatter far beyond their standard errors (sine-spring at 1-2
// kHz: the inertia +4 to +50 %, at 2-13 standard errors). The standard errors' ratio measures
// the share: for one parameter, se / se_plain = B / A = 1 / (1 - share).
void flag_estimates_resting_on_the_noise_model(const std::vector<int>& free,
                                               const LeastSquaresSummary& s, double max_share,
                                               std::vector<ParameterEstimate>& estimates) {
  // No uncertainty (a solve that failed before it) leaves both empty: nothing to compare.
  if (s.standard_errors.size() == 0 ||
      s.standard_errors_without_term.size() != s.standard_errors.size())
    return;
  for (std::size_t f = 0; f < free.size(); ++f) {
    ParameterEstimate& e = estimates[static_cast<std::size_t>(free[f])];
    const double plain = s.standard_errors_without_term[static_cast<Eigen::Index>(f)];
    const double ratio = e.standard_error / plain;
    if (!e.flags.empty() || !(plain > 0.0) || !std::isfinite(ratio) ||
        ratio <= 1.0 / (1.0 - max_share))
      continue;
    e.flags.push_back(fmt::format(
        "rests on the input-noise model: compensating the current's and load's noise cancels "
        "{:.0f} % of its information here (its standard error is {:.2f}x plain least squares'), "
        "so its value depends on how well that noise is known, beyond what its standard error "
        "shows: record faster (one step then integrates less of the inputs' noise) or with more "
        "excitation, or fix it from the datasheet",
        100.0 * (1.0 - 1.0 / ratio), ratio));
  }
}

namespace {

// "Not determined" or "poorly determined" when the standard error exceeds max_relative_stderr of
// the value; true when it flagged.
bool flag_relative_standard_error(const IdentificationOptions& options, ParameterEstimate& e) {
  if (e.standard_error <= options.max_relative_stderr * std::abs(e.value)) return false;
  e.flags.push_back(
      e.standard_error > 1e4 * std::abs(e.value) || !std::isfinite(e.standard_error)
          ? std::string("not determined at all by this recording (standard error beyond "
                        "10^4 times the value)")
          : fmt::format("poorly determined: standard error {:.3g} is {:.0f} % of the value",
                        e.standard_error, 100.0 * e.standard_error / std::abs(e.value)));
  return true;
}

}  // namespace

// The play between nut and rod, on the kinematic parity (estimation/kinematic_parity.h) with the
// identified lead: the one-step rows restart from the measured rod and cannot see it. Only when
// the model has a play (ParameterRole::kinematic_play) that is not held, and the recordings have
// position and velocity.
void identify_kinematic_play(const std::vector<Recording>& recordings,
                             const IdentificationOptions& options, IdentificationResult& result) {
  const Parameter* play = result.model.kinematic_play();
  if (!play || !has_kinematic_parity(recordings) ||
      std::count(options.fixed.begin(), options.fixed.end(), play->name) > 0)
    return;
  const std::string name = play->name;
  const double min = play->min, max = play->max;
  const Parameter* flank = result.model.parameter_with_role(ParameterRole::kinematic_flank);
  const bool fit_flank =
      flank && std::count(options.fixed.begin(), options.fixed.end(), flank->name) == 0;
  const KinematicParity p = kinematic_parity_of(result.model, recordings, true, fit_flank);
  if (fit_flank) {
    const std::string flank_name = flank->name;  // set_value below may move the parameters
    for (ParameterEstimate& e : result.parameters)
      if (e.name == flank_name) e.value = flank_value(p.flank), e.fixed = false;
    result.model.parameters().set_value(flank_name, flank_value(p.flank));
  }
  for (ParameterEstimate& e : result.parameters)
    if (e.name == name) {
      e.value = std::clamp(p.gap_m, min, max);
      e.standard_error = p.gap_stderr_m;
      e.fixed = false;
      if (flag_relative_standard_error(options, e))
        e.flags.back() += " (on the kinematic parity: the recording needs position reversals)";
      result.model.parameters().set_value(name, e.value);
    }
}

std::optional<KinematicLead> lead_from_the_kinematic_parity(
    const std::vector<Recording>& recordings, EmaModel& start, std::vector<int>& free) {
  const auto it = std::find(free.begin(), free.end(), static_cast<int>(kScrewLead));
  if (it == free.end() || !has_kinematic_parity(recordings)) return std::nullopt;
  // a speed derived from the rod or its command (an import's velocity_from) restates the rod: the
  // parity then measures the derivation, not the screw, and the fit keeps the lead
  if (!velocity_derived_from(recordings).empty()) return std::nullopt;
  const KinematicLead lead = kinematic_lead(recordings, start.parameter("screw_lead_m"));
  const Parameter& p = start.parameters().all()[kScrewLead];
  if (!std::isfinite(lead.lead_m) || lead.lead_m < p.min || lead.lead_m > p.max)
    return std::nullopt;  // the rod did not move enough, or moved apart from the speed: fit it
  start.parameters().set_value(p.name, lead.lead_m);
  free.erase(it);
  return lead;
}

void report_kinematic_lead(const KinematicLead& lead, const IdentificationOptions& options,
                           IdentificationResult& result) {
  ParameterEstimate& e = result.parameters[kScrewLead];
  e.standard_error = lead.stderr_m;
  e.fixed = false;
  if (flag_relative_standard_error(options, e))
    e.flags.back() += " (on the kinematic parity: the rod's travel against the integrated speed)";
}

// The estimate of free parameter p (column f of the fit) with its flags in words: at a bound,
// a large relative standard error, correlated beyond options.max_correlation with another.
ParameterEstimate estimate_of(const Parameter& p, Eigen::Index f, const std::vector<int>& free,
                              const ParameterSet& ps, const LeastSquaresSummary& s,
                              const IdentificationOptions& options) {
  // Ipopt may end a hair outside a bound (its bound relaxation): report the bounded value.
  ParameterEstimate e{p.name, p.unit, std::clamp(s.parameters[f], p.min, p.max), 0.0, p.value,
                      false,  {}};
  e.standard_error = s.standard_errors.size() ? s.standard_errors[f] : NAN;
  const double range = p.max - p.min;
  if (e.value - p.min < options.bound_tolerance * range ||
      p.max - e.value < options.bound_tolerance * range)
    e.flags.push_back(fmt::format(
        "at its bound ({} in [{}, {}]): the optimum lies outside, or the data do not pull "
        "it inward",
        e.value, p.min, p.max));
  flag_relative_standard_error(options, e);
  for (std::size_t g = 0; g < free.size(); ++g)
    if (static_cast<Eigen::Index>(g) != f && s.correlation.size() &&
        std::abs(s.correlation(f, static_cast<Eigen::Index>(g))) > options.max_correlation)
      e.flags.push_back(
          fmt::format("correlated with {} (rho = {:+.4f}): this recording cannot separate them",
                      ps.all()[static_cast<std::size_t>(free[g])].name,
                      s.correlation(f, static_cast<Eigen::Index>(g))));
  return e;
}

// The flattest direction of the scaled J'J, in words: who trades off against whom (nothing when
// every direction is determined).
void warn_flattest_direction(const LeastSquaresSummary& s, const std::vector<std::string>& names,
                             std::vector<std::string>& warnings) {
  // The eigenvalues are of the unit-diagonal J'J (least_squares.h): on the tests' recordings an
  // exact collinearity gives 1e-16, b against T_c at constant speed 4e-7, and every direction a
  // recording determines 1.4e-4 or more.
  if (!(s.jtj_eigenvalues.size() > 1 && s.jtj_eigenvalues.maxCoeff() > 0 &&
        s.jtj_eigenvalues[0] < 1e-6 * s.jtj_eigenvalues.maxCoeff()))
    return;
  Eigen::VectorXd v = s.jtj_eigenvectors.col(0);
  const double largest = v.cwiseAbs().maxCoeff();
  // An eigenvector's sign is arbitrary: the first parameter taking part is the one "rising", so
  // the sentence does not change with round-off.
  for (Eigen::Index j = 0; j < v.size(); ++j)
    if (std::abs(v[j]) > 0.2 * largest) {
      if (v[j] < 0) v = -v;
      break;
    }
  std::vector<std::string> up, down;
  for (Eigen::Index j = 0; j < v.size(); ++j)
    if (std::abs(v[j]) > 0.2 * largest)
      (v[j] > 0 ? up : down).push_back(names[static_cast<std::size_t>(j)]);
  const std::string advice = "fix one from the datasheet or record more excitation";
  if (up.size() + down.size() == 1) {
    warnings.push_back(fmt::format("{} is not determined by this recording: {}",
                                   up.empty() ? down[0] : up[0], advice));
  } else if (up.size() == 2 && down.empty()) {
    warnings.push_back(
        fmt::format("{} and {} only enter together here (as their ratio): the data cannot tell "
                    "them apart; {}",
                    up[0], up[1], advice));
  } else if (up.size() == 1 && down.size() == 1) {
    warnings.push_back(
        fmt::format("{} and {} trade off against each other here (one up, the other down, the "
                    "fit unchanged): {}",
                    up[0], down[0], advice));
  } else if (down.empty()) {
    warnings.push_back(
        fmt::format("{} rising together leave the fit unchanged: {}", fmt::join(up, ", "), advice));
  } else {
    warnings.push_back(fmt::format("{} rising against {} falling leaves the fit unchanged: {}",
                                   fmt::join(up, ", "), fmt::join(down, ", "), advice));
  }
}

// Where the model estimates the load (an effect that models_the_load), what it took the load to
// be, per recording, in the effect's own words (EffectTraits::fit_caution).
void add_estimated_load_cautions(const std::vector<Recording>& recordings,
                                 const IdentificationResult& result,
                                 std::vector<std::string>& cautions) {
  std::vector<std::string> unmeasured;
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    const RateGroup* g = recordings[k].group_of("velocity");
    if (g && !g->has("load")) unmeasured.push_back(std::to_string(k + 1));
  }
  const std::string where =
      unmeasured.empty()
          ? std::string("Beyond the measured load")
          : fmt::format("Recording{} {} {} no load channel", unmeasured.size() > 1 ? "s" : "",
                        fmt::join(unmeasured, ", "), unmeasured.size() > 1 ? "have" : "has");
  for (const Effect* effect : result.model.effects()) {
    if (!effect->traits().models_the_load || effect->traits().fit_caution.empty()) continue;
    std::vector<std::string> estimates;
    for (const ParameterSpec& spec : effect->parameters())
      for (const ParameterEstimate& e : result.parameters)
        if (e.name == spec.name)
          estimates.push_back(e.fixed
                                  ? fmt::format("{} = {:.4g} {} (fixed)", e.name, e.value, e.unit)
                                  : fmt::format("{} = {:.4g} +- {:.2g} {}", e.name, e.value,
                                                e.standard_error, e.unit));
    cautions.push_back(fmt::format("{}: {}", where,
                                   fmt::format(fmt::runtime(effect->traits().fit_caution),
                                               effect->name(), fmt::join(estimates, ", "))));
  }
}

// A channel whose second differences are its motion more than its noise (lib/numerics/
// noise_sigma.h: NoiseEstimate) is weighted by the third differences' estimate; said once each.
void add_motion_dominated_noise_cautions(const std::vector<Series>& data,
                                         std::vector<std::string>& cautions) {
  std::set<std::string> said;
  for (const Series& s : data) {
    const std::pair<const char*, const std::vector<double>*> channels[] = {
        {"velocity", &s.w}, {"current", &s.i},     {"load", &s.f},
        {"position", &s.x}, {"temp_motor", &s.tw}, {"temp_nut", &s.tn}};
    for (const auto& [name, y] : channels) {
      if (y->empty() || said.count(name)) continue;
      const NoiseEstimate n = sensor_noise(*y);
      if (!n.motion_dominated) continue;
      said.insert(name);
      cautions.push_back(fmt::format(
          "{}: its second differences are mostly the motion's curvature at this rate (noise "
          "{:.3g} from them, {:.3g} from third differences); the fit weights it by the second "
          "figure, and its misfit is not taken for the sensor's noise.",
          name, n.from_second, n.from_third));
    }
  }
}

}  // namespace emadiag::detail
