#include "estimation/fit_usability.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "estimation/ema_identification.h"

namespace emadiag {
namespace {

// A parameter of either sign (an offset: its physical range has no lower end) has no scale in its
// value, which may rightly be near 0: its standard error is judged against 1e-3 of its range as
// well (the scale identification's hold_undetermined gives it).
double signed_scale(const Parameter& p) {
  return std::isinf(p.physical.lower) ? 1e-3 * (p.max - p.min) : 0.0;
}

// The sentences that make a fit unusable, one per parameter and reason.
void parameter_reasons(const IdentificationResult& r, const FitUsabilityOptions& o,
                       std::vector<std::string>& why, std::vector<std::string>& named) {
  for (const ParameterEstimate& e : r.parameters) {
    if (e.fixed) continue;
    const Parameter& p = r.model.parameters().all()[r.model.parameters().index(e.name)];
    const double range = p.max - p.min;
    const std::size_t before = why.size();
    if (e.value - p.min <= o.bound_tolerance * range ||
        p.max - e.value <= o.bound_tolerance * range)
      why.push_back(
          fmt::format("{} = {:.4g} {} sits at its bound (range {:.4g} to {:.4g}): the "
                      "optimum lies outside it, or nothing in the data pulls it inward.",
                      e.name, e.value, e.unit, p.min, p.max));
    if (!std::isfinite(e.standard_error) || e.standard_error == 0.0)
      why.push_back(fmt::format("{} has a standard error of {}: the fit cannot say what it is.",
                                e.name, e.standard_error));
    else if (e.standard_error > o.max_relative_stderr * std::abs(e.value) &&
             !(signed_scale(p) > 0 && e.standard_error <= o.max_relative_stderr * signed_scale(p)))
      why.push_back(fmt::format(
          "{} = {:.4g} {} has a standard error of {:.3g} ({:.3g} % of its value): the data do not "
          "determine it.",
          e.name, e.value, e.unit, e.standard_error, 100.0 * e.standard_error / std::abs(e.value)));
    if (why.size() > before) named.push_back(e.name);
  }
  const Eigen::MatrixXd& c = r.summary.correlation;
  const auto n = static_cast<Eigen::Index>(r.free_names.size());
  if (c.rows() != n) return;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (std::abs(c(i, j)) > o.max_correlation) {
        named.push_back(r.free_names[static_cast<std::size_t>(i)]);
        named.push_back(r.free_names[static_cast<std::size_t>(j)]);
        why.push_back(fmt::format(
            "{} and {} are correlated (rho = {:+.4f}): this recording cannot separate them, and "
            "neither value means anything alone.",
            r.free_names[static_cast<std::size_t>(i)], r.free_names[static_cast<std::size_t>(j)],
            c(i, j)));
      }
}

}  // namespace

FitUsability assess_fit_usability(const IdentificationResult& r, const FitUsabilityOptions& o) {
  FitUsability u;
  if (!r.summary.converged())
    u.cautions.push_back(fmt::format("The fit did not converge ({}).", r.summary.message));
  parameter_reasons(r, o, u.cautions, u.undetermined);
  std::sort(u.undetermined.begin(), u.undetermined.end());
  u.undetermined.erase(std::unique(u.undetermined.begin(), u.undetermined.end()),
                       u.undetermined.end());
  u.usable = u.cautions.empty();
  if (!r.held_undetermined.empty())
    u.cautions.push_back(
        fmt::format("Held at their start values because the recordings cannot determine them: {}.",
                    fmt::join(r.held_undetermined, ", ")));
  if (r.left_out_rows > 0)
    u.cautions.push_back(
        fmt::format("{} of {} rows were left out as outlying.", r.left_out_rows, r.rows));
  return u;
}

}  // namespace emadiag
