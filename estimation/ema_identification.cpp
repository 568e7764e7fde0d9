#include "estimation/ema_identification.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "estimation/ema_output_error.h"
#include "estimation/fit_usability.h"
#include "estimation/identifiability_report.h"
#include "estimation/identification_series.h"
#include "estimation/model_fit.h"
#include "estimation/outlier_refits.h"
#include "estimation/parameter_selection.h"
#include "estimation/prepared_recordings.h"
#include "lib/error.h"

namespace emadiag {

using namespace detail;

double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat) {
  EMADIAG_CHECK(y.size() == yhat.size(), "one prediction per measurement");
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double e = 0, d = 0;
  for (std::size_t k = 0; k < y.size(); ++k)
    e += (y[k] - yhat[k]) * (y[k] - yhat[k]), d += (y[k] - mean) * (y[k] - mean);
  return d > 0 ? 100.0 * (1.0 - std::sqrt(e / d)) : NAN;
}

std::string fit_text(double fit_percent, int decimals) {
  return std::isfinite(fit_percent) ? fmt::format("{:.{}f}", fit_percent, decimals) : "n/a";
}

DerivativeCheck check_identification_derivatives(const EmaModel& start,
                                                 const std::vector<Recording>& recordings,
                                                 const IdentificationOptions& options) {
  const std::vector<Series> data = series_of(recordings, load_channel_for(start));
  std::vector<std::string> warnings, names;
  const std::vector<int> free = free_parameters(start, data, options, warnings);
  const EmaOutputError problem(start, data, free, options);
  Eigen::VectorXd q0, lo, hi, r1, r2;
  start_and_bounds(start, data, free, q0, lo, hi, names);
  Eigen::MatrixXd Ja, Jf;
  problem.jacobian(q0, r1, Ja);
  problem.finite_difference_jacobian(q0, r2, Jf);
  const Eigen::MatrixXd H = problem.normal_matrix(Ja), dense = Ja.transpose() * Ja;
  DerivativeCheck c{(Ja - Jf).cwiseAbs().maxCoeff(),   Jf.cwiseAbs().maxCoeff(),
                    static_cast<int>(Ja.rows()),       static_cast<int>(Ja.cols()),
                    (H - dense).cwiseAbs().maxCoeff(), dense.cwiseAbs().maxCoeff()};
  Eigen::VectorXd g;
  problem.cost_term(q0, &g, nullptr);
  c.max_term_gradient_difference =
      (g - problem.finite_difference_cost_term_gradient(q0)).cwiseAbs().maxCoeff();
  c.max_term_gradient_entry = g.cwiseAbs().maxCoeff();
  return c;
}

namespace {

// A fit that stopped before converging (Ipopt's iteration limit, or its step computation failing
// on a flat direction) is tried once more: the parameters the recordings cannot determine at the
// best point found (hold_undetermined's test there, not at the start) are held at their start
// values and the rest refitted from that point. On 20 s of foreign recordings whose temperatures
// start off their steady state, the thermal resistances and the ambient trade off exactly
// (rho = -1.0000), and the first fit wandered to an ambient of 257 K before failing. Where the
// best point leaves nothing undetermined, the same parameters are refitted from it: Ipopt's step
// computation failed on a near-flat thermal direction (rho = -0.9993) of a foreign stand's
// friction-heated nut, and a restart from that point (its barrier and scaling started afresh)
// converges. The second fit is kept when it converges; the warnings say what was held and why.
struct SecondFit {
  std::vector<int> free;
  std::unique_ptr<EmaModel> start;  // the problem reads it: it lives as long
  std::unique_ptr<EmaOutputError> problem;
  Eigen::VectorXd lo, hi;
};
std::optional<SecondFit> refit_holding_what_the_fit_left_undetermined(
    const EmaModel& start, const std::vector<Series>& data, const std::vector<int>& free,
    const IdentificationOptions& options, IdentificationResult& result) {
  const LeastSquaresSummary first = result.summary;
  if (first.converged() || !options.hold_undetermined || first.parameters.size() == 0)
    return std::nullopt;
  EmaModel at_best = start;
  for (std::size_t j = 0; j < free.size(); ++j)
    at_best.parameters().set_value(start.parameters().all()[static_cast<std::size_t>(free[j])].name,
                                   first.parameters[static_cast<Eigen::Index>(j)]);
  IdentificationResult held;
  SecondFit out;
  out.free = hold_undetermined(at_best, data, free, options, held);
  const bool restart = out.free.size() == free.size();
  std::vector<std::string> names;
  const auto fit_from_best = [&]() {
    for (const std::string& name : held.held_undetermined)
      at_best.parameters().set_value(name, start.parameter(name));
    out.start = std::make_unique<EmaModel>(at_best);
    out.problem = std::make_unique<EmaOutputError>(*out.start, data, out.free, options, &start);
    Eigen::VectorXd q0;
    names.clear();
    start_and_bounds(*out.start, data, out.free, q0, out.lo, out.hi, names);
    return solve_least_squares(*out.problem, q0, out.lo, out.hi, options.solver);
  };
  LeastSquaresSummary second = fit_from_best();
  if (!second.converged() && restart) {
    // A structural option of the base model (the power flow switch's width) that the fit cannot
    // settle is held at its start: under a constant load opposing the motion, a rig whose switch
    // is sharp pulls the width to its bound along the torque constant's trade with the efficiency.
    const std::size_t before = out.free.size();
    out.free = hold_base_model_shapes(start, std::move(out.free), held);
    if (out.free.size() == before) return std::nullopt;
    second = fit_from_best();
  }
  if (!second.converged()) return std::nullopt;
  second.iterations += first.iterations;
  if (held.held_undetermined.empty()) {
    result.warnings.push_back(fmt::format(
        "a first fit stopped before converging ({}); refitted from its best point, it converged",
        first.message));
    result.free_names = std::move(names);
    result.summary = std::move(second);
    return out;
  }
  std::vector<std::string> what;
  for (const std::string& name : held.held_undetermined)
    what.push_back(fmt::format("{} (held at {:g}, the start)", name, start.parameter(name)));
  result.warnings.push_back(fmt::format(
      "a first fit stopped before converging ({}); at its best point the recordings do not "
      "determine {}: the rest was refitted from there; fix them from a datasheet, or record what "
      "informs them",
      first.message, fmt::join(what, ", ")));
  result.held_undetermined.insert(result.held_undetermined.end(), held.held_undetermined.begin(),
                                  held.held_undetermined.end());
  result.free_names = std::move(names);
  result.summary = std::move(second);
  return out;
}

// Each parameter's estimate, in the model's order: the free ones from the fit with their flags
// (estimate_of), the others at their values, marked fixed (and held, when identification held
// them); the identified model takes the estimates.
void collect_estimates(const ParameterSet& ps, const std::vector<int>& free,
                       const IdentificationOptions& options, IdentificationResult& result) {
  for (std::size_t j = 0; j < ps.size(); ++j) {
    const Parameter& p = ps.all()[j];
    const auto it = std::find(free.begin(), free.end(), static_cast<int>(j));
    if (it == free.end()) {
      result.parameters.push_back({p.name, p.unit, p.value, 0.0, p.value, true, {}});
      if (std::count(result.held_undetermined.begin(), result.held_undetermined.end(), p.name))
        result.parameters.back().flags.push_back(
            "held: the recording does not determine it (see the note)");
      continue;
    }
    result.parameters.push_back(estimate_of(p, static_cast<Eigen::Index>(it - free.begin()), free,
                                            ps, result.summary, options));
    result.model.parameters().set_value(p.name, result.parameters.back().value);
  }
}

// The fit at the solution over every row, the left-out ones too: its cost and objective, the
// rows, the fit % per channel and the channels' noise sigmas.
void measure_the_fit(EmaOutputError& problem, IdentificationResult& result) {
  const Eigen::VectorXd& q = result.summary.parameters;
  Eigen::VectorXd r;
  problem.residuals_of_every_row(q, r);
  result.cost_every_row = 0.5 * r.squaredNorm();
  const std::vector<int> left_out = problem.left_out_rows();
  problem.leave_out_rows({});
  result.objective_every_row = result.cost_every_row + problem.cost_term(q, nullptr, nullptr);
  problem.leave_out_rows(left_out);
  result.rows = static_cast<int>(r.size());
  for (const auto& [name, yy] : problem.predictions(r))
    result.fit_percent[name] = fit_percent(yy.first, yy.second);
  result.noise_sigma = problem.channel_sigmas();
}

IdentificationResult identify_once(const EmaModel& given, const PreparedRecordings& prepared,
                                   const IdentificationOptions& options) {
  const std::vector<Recording>& recordings = prepared.recordings();
  require_rotor_angle(given, recordings);
  const std::vector<Series>& data = prepared.series_for(given);
  require_varying_outputs(data);
  IdentificationResult result;
  result.warnings = prepared.input_resolution_warnings();
  EmaModel start = given;  // with the lead from the kinematic parity, where it is free
  std::vector<int> free = free_parameters(start, data, options, result.warnings);
  const std::optional<KinematicLead> lead = lead_from_the_kinematic_parity(recordings, start, free);
  result.model = start;
  const ParameterSet& ps = start.parameters();
  free = hold_the_torque_scale(start, recordings, std::move(free), result);
  free = hold_an_unexercised_switch(start, data, std::move(free), result);
  free = hold_undetermined(start, data, free, options, result);
  auto problem_ptr = std::make_unique<EmaOutputError>(start, data, free, options);
  Eigen::VectorXd q0, lo, hi;
  start_and_bounds(start, data, free, q0, lo, hi, result.free_names);
  result.summary = solve_least_squares(*problem_ptr, q0, lo, hi, options.solver);
  if (result.summary.status == SolverStatus::invalid_start) {
    Eigen::VectorXd r;
    if (problem_ptr->residuals_of_every_row(q0, r))
      throw_if_a_residual_overflows(r, problem_ptr->row_info());
    throw_non_finite_prediction(data);
  }
  std::optional<SecondFit> again =
      refit_holding_what_the_fit_left_undetermined(start, data, free, options, result);
  if (again)
    free = again->free, problem_ptr = std::move(again->problem), lo = again->lo, hi = again->hi;
  EmaOutputError& problem = *problem_ptr;
  leave_out_outlying_rows(problem, lo, hi, options, result);
  const LeastSquaresSummary& s = result.summary;

  collect_estimates(ps, free, options, result);
  if (lead) report_kinematic_lead(*lead, options, result);
  identify_kinematic_play(recordings, options, result);
  flag_estimates_resting_on_the_noise_model(free, s, options.max_noise_share, result.parameters);
  flag_estimates_resting_on_few_rows(problem, free, s, options.max_few_rows_shift,
                                     result.parameters);
  flag_estimates_moving_with_the_left_out_rows(problem, lo, hi, options, free, result);
  warn_flattest_direction(s, result.free_names, result.warnings);
  measure_the_fit(problem, result);
  FitUsability usability = assess_fit_usability(result);
  result.usable = usability.usable;
  result.undetermined = std::move(usability.undetermined);
  result.cautions = std::move(usability.cautions);
  add_motion_dominated_noise_cautions(data, result.cautions);
  add_estimated_load_cautions(recordings, result, result.cautions);
  return result;
}

}  // namespace

IdentificationResult identify_parameters(const EmaModel& start,
                                         const std::vector<Recording>& recordings,
                                         const IdentificationOptions& options) {
  return identify_parameters(start, PreparedRecordings(recordings), options);
}

IdentificationResult identify_parameters(const EmaModel& start, const PreparedRecordings& prepared,
                                         const IdentificationOptions& options) {
  IdentificationResult first = identify_once(start, prepared, options);
  // An unmeasured load that starts at 0 gives what scales it (the efficiency) no information at
  // the start, so hold_undetermined holds it: judged again from the load the first fit found.
  const auto held = [&](const IdentificationResult& r) {
    return static_cast<long>(r.held_undetermined.size()) -
           std::count(r.held_undetermined.begin(), r.held_undetermined.end(),
                      base_parameter_specs()[kTorqueConstant].name);
  };
  if (!start.models_the_load() || held(first) == 0 || !first.converged()) return first;
  return identify_once(first.model, prepared, options);
}

ModelFit evaluate_model_fit(const EmaModel& model, const std::vector<Recording>& recordings,
                            const std::vector<std::string>& parameters,
                            const IdentificationOptions& options, const EmaModel* weights_from) {
  return evaluate_model_fit(model, PreparedRecordings(recordings), parameters, options,
                            weights_from);
}

ModelFit evaluate_model_fit(const EmaModel& model, const PreparedRecordings& prepared,
                            const std::vector<std::string>& parameters,
                            const IdentificationOptions& options, const EmaModel* weights_from) {
  const std::vector<Series>& data = prepared.series_for(model);
  const ParameterSet& ps = model.parameters();
  // 1. the nuisance: initial temperatures, from each recording's first thermal block (its mean
  // holds the sensor noise to sigma / sqrt(block); fitting them by Ipopt cost 4x the whole
  // comparison and moved the fit by less than the noise)
  Eigen::VectorXd temps(0), lo, hi;
  {
    std::vector<double> t;
    for (const Series& s : data)
      if (s.has_thermal) {
        const std::size_t B =
            std::min(s.tw.size(), thermal_block_length(s, options.thermal_step_s));
        double tw = 0, tn = 0;
        for (std::size_t k = 0; k < B; ++k)
          tw += s.tw[k] / static_cast<double>(B), tn += s.tn[k] / static_cast<double>(B);
        t.push_back(tw), t.push_back(tn);
      }
    temps = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
  }
  // 2. residuals and the Jacobian of the asked-for parameters and the nuisance
  std::vector<int> free;
  for (const std::string& p : parameters) free.push_back(static_cast<int>(ps.index(p)));
  const EmaOutputError problem(model, data, free, options, weights_from);
  ModelFit fit;
  Eigen::VectorXd q0;
  fit.columns.clear();
  start_and_bounds(model, data, free, q0, lo, hi, fit.columns);
  q0.tail(temps.size()) = temps;
  fit.nuisance_columns = static_cast<std::size_t>(temps.size());
  const bool ok =
      parameters.empty() ? problem.residuals(q0, fit.r) : problem.jacobian(q0, fit.r, fit.J);
  if (!ok || !fit.J.allFinite()) throw_non_finite_prediction(data);
  fit.rows = problem.row_info();
  EMADIAG_CHECK(fit.rows.size() == static_cast<std::size_t>(fit.r.size()), "one row per residual");
  throw_if_a_residual_overflows(fit.r, fit.rows);
  fit.cost = 0.5 * fit.r.squaredNorm();
  fit.channels = problem.predictions(fit.r);  // from the residuals just computed
  fit.sigma = problem.channel_sigmas();
  return fit;
}

}  // namespace emadiag
