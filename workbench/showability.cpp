#include "workbench/showability.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "estimation/kinematic_parity.h"
#include "workbench/excitation.h"
#include "workbench/explain_context.h"

namespace emadiag::explain_steps {

namespace {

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
    double n = 0;  // the fewest periods a revolution explain tries: the slowest ripple
    for (const ParameterSpec& s : e.parameters())
      if (s.name == periods)
        n = s.refit_grid.empty() ? s.default_value
                                 : *std::min_element(s.refit_grid.begin(), s.refit_grid.end());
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

}  // namespace

bool angle_period_resolved(const Context& x, const Effect& e, const std::vector<double>& shape) {
  const std::string_view periods = e.traits().periods_per_rev_parameter;
  if (periods.empty()) return true;
  for (const auto& [s, n] : shape_values(e, shape))
    if (s->name == periods)
      return resolved_angle_period_share(x.recordings, n, x.o.min_samples_per_angle_period).share >=
             x.o.min_resolved_angle_share;
  return true;
}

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

std::vector<std::string> data_cautions(const Context& x, const std::vector<std::string>& hidden) {
  std::vector<std::string> out;
  for (const std::string& w : x.prepared.input_resolution_warnings()) out.push_back(w + ".");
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

}  // namespace emadiag::explain_steps
