#include "workbench/effort_model.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "lib/error.h"
#include "lib/numerics/central_difference.h"

namespace emadiag {
namespace {

enum class RowKind { kUnused, kExtending, kRetracting, kHold };

std::vector<RowKind> classify_rows(const std::vector<double>& v, double steady_fraction,
                                   double& stroke_speed) {
  double peak = 0.0;
  for (double w : v) peak = std::max(peak, std::abs(w));
  std::vector<RowKind> kind(v.size(), RowKind::kUnused);
  double sum = 0.0;
  int moving = 0;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    const double lo = std::min({std::abs(v[k - 1]), std::abs(v[k]), std::abs(v[k + 1])});
    const double hi = std::max({std::abs(v[k - 1]), std::abs(v[k]), std::abs(v[k + 1])});
    const bool one_sign = v[k - 1] * v[k] > 0.0 && v[k] * v[k + 1] > 0.0;
    if (one_sign && lo >= steady_fraction * peak) {
      kind[k] = v[k] > 0.0 ? RowKind::kExtending : RowKind::kRetracting;
      sum += std::abs(v[k]);
      ++moving;
    } else if (hi <= 1e-3 * peak) {
      kind[k] = RowKind::kHold;
    }
  }
  stroke_speed = moving > 0 ? sum / moving : 0.0;
  return kind;
}

// theta = argmin |A theta - b|, A's rows (1, moving, moving * stroke sign) or, for a current
// magnitude, (1, moving * stroke sign, moving); its residual RMS and standard errors.
void solve_effort(const std::vector<Eigen::Vector3d>& rows, const std::vector<double>& y,
                  EffortFit& fit) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t r = 0; r < rows.size(); ++r) A.row(static_cast<Eigen::Index>(r)) = rows[r];
  const Eigen::Map<const Eigen::VectorXd> b(y.data(), static_cast<Eigen::Index>(y.size()));
  const Eigen::Matrix3d AtA = A.transpose() * A;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(AtA);
  fit.theta = ldlt.solve(A.transpose() * b);
  const Eigen::VectorXd r = b - A * fit.theta;
  const double dof = static_cast<double>(rows.size()) - 3.0;
  const double s2 = r.squaredNorm() / std::max(dof, 1.0);
  fit.residual_rms_A = std::sqrt(r.squaredNorm() / static_cast<double>(rows.size()));
  fit.standard_error = (s2 * ldlt.solve(Eigen::Matrix3d::Identity()).diagonal()).cwiseSqrt();
}

// What the fit cannot say: without a motor-side speed, with one stroke speed, from a magnitude.
void add_effort_cautions(const Recording& recording, bool has_command, bool magnitude,
                         EffortFit& fit) {
  // A speed derived from the rod (a column mapping's velocity_from) is no motor-side channel.
  if (!recording.has("velocity") || recording.velocity_derived_from()) {
    fit.cautions.push_back(fmt::format(
        "No speed channel: the rod's speed is taken from {}{}.", fit.speed_source,
        has_command ? ", assuming the rod follows its command (a stepper that does not lose steps)"
                    : ""));
    fit.cautions.push_back(
        "Backlash cannot show: play needs a motor-side angle (a speed or angle channel) beside the "
        "rod's position, so a change here is never named backlash.");
  }
  fit.cautions.push_back(fmt::format(
      "One stroke speed ({:.3g} mm/s): the friction effort is Coulomb and viscous friction "
      "together at that speed.",
      fit.stroke_speed_m_s * 1e3));
  if (magnitude)
    fit.cautions.push_back(
        "The current is a magnitude (never negative): effort is read from how much current the "
        "drive spends, in amperes; a drive at its current limit spends no more when the work "
        "grows, which the stroke's mean cannot tell.");
}

}  // namespace

EffortFit fit_effort(const Recording& recording, const std::string& name,
                     const EffortOptions& options) {
  EffortFit fit;
  const bool has_command = recording.has("position_cmd");
  if (!has_command && !recording.has("position"))
    throw InputError(fmt::format(
        "{}: the effort model needs position_cmd or position to know when the rod moves", name));
  const Channel& current = recording.channel("current");
  fit.speed_source = has_command ? "position_cmd" : "position";
  const Channel& x = recording.channel(fit.speed_source);
  if (x.samples.size() != current.samples.size() || x.sample_rate_hz != current.sample_rate_hz)
    throw InputError(
        fmt::format("{}: {} and current must share a rate group", name, fit.speed_source));
  fit.sample_rate_hz = x.sample_rate_hz;
  fit.current =
      std::all_of(current.samples.begin(), current.samples.end(), [](double i) { return i >= 0.0; })
          ? CurrentKind::kMagnitude
          : CurrentKind::kSigned;
  const std::vector<RowKind> kind = classify_rows(central_difference(x.samples, x.sample_rate_hz),
                                                  options.steady_fraction, fit.stroke_speed_m_s);
  const bool magnitude = fit.current == CurrentKind::kMagnitude;
  std::vector<Eigen::Vector3d> rows;
  std::vector<double> y;
  for (std::size_t k = 0; k < kind.size(); ++k) {
    if (kind[k] == RowKind::kUnused) continue;
    const double moving = kind[k] == RowKind::kHold ? 0.0 : 1.0;
    const double s = kind[k] == RowKind::kExtending ? 1.0 : -1.0;
    rows.emplace_back(1.0, magnitude ? moving : moving * s, magnitude ? moving * s : moving);
    y.push_back(current.samples[k]);
    fit.rows_extending += kind[k] == RowKind::kExtending;
    fit.rows_retracting += kind[k] == RowKind::kRetracting;
    fit.rows_hold += kind[k] == RowKind::kHold;
  }
  if (fit.rows_extending + fit.rows_retracting == 0)
    throw InputError(
        fmt::format("{}: no steady stroke (the {} never holds a speed within {:g} "
                    "of its peak for three samples)",
                    name, fit.speed_source, options.steady_fraction));
  if (fit.rows_extending == 0 || fit.rows_retracting == 0 || fit.rows_hold == 0)
    throw InputError(fmt::format(
        "{}: the effort model needs both strokes and a hold ({} rows extending, {} retracting, "
        "{} at hold): with one of them missing friction and load effort are one number",
        name, fit.rows_extending, fit.rows_retracting, fit.rows_hold));
  solve_effort(rows, y, fit);
  add_effort_cautions(recording, has_command, magnitude, fit);
  return fit;
}

}  // namespace emadiag
