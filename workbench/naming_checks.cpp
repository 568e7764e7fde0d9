#include "workbench/naming_checks.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "lib/model/effects_catalog.h"
#include "workbench/explain_context.h"
#include "workbench/friction_signature.h"
#include "workbench/held_out_prediction.h"

namespace emadiag::explain_steps {

namespace {

// An effect acting at low speed only (Stribeck friction) is named only where the residual within
// its band looks like friction (friction_signature.h): a misfit of the power flow's switch near
// the reversals is absorbed by its refit as well (on the foreign stand with a sharp switch,
// +642 dBIC on 10 s of a nominal spring-load recording), but is not friction-like in every
// quadrant of speed and power (there it was anti-friction in all four).
std::optional<Refusal> low_speed_refusal(const Context& x, const Screened& sc) {
  const Effect& e = find_effect(sc.c.effect);
  if (!e.acts_at_low_speed_only() || sc.shape.empty()) return std::nullopt;
  // twice the refitted fall-off speed: the grid's start (up to 20 rad/s) would dilute the band
  const double speed = sc.refitted_shape.empty() ? sc.shape[0] : sc.refitted_shape[0];
  const FrictionSignature s = low_speed_friction_signature(x.f0, 2.0 * speed, x.f);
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

// An effect of the actuator (every mechanical one of the catalog) acts alike wherever the rod
// is, so its refit gains on both halves of the stroke (ExplainOptions::min_stroke_half_share); a
// gain on one half alone is something at fixed rod positions: a friction band of the screw, a
// fixture's load, which the catalog lacks.
std::optional<Refusal> stroke_refusal(const Context& x, const Screened& sc) {
  if (!sc.stroke_half_drops || domain_of(find_effect(sc.c.effect)) != ParameterDomain::mechanical)
    return std::nullopt;
  const auto [below, above] = *sc.stroke_half_drops;
  const double total = std::max(0.0, below) + std::max(0.0, above);
  if (total <= 0 || std::min(below, above) >= x.o.min_stroke_half_share * total)
    return std::nullopt;
  const char* where = below > above ? "below" : "above";
  return Refusal{
      sc.c.effect,
      fmt::format("; its signature does not hold: {:.0f} % of its refit's gain is on the half of "
                  "the stroke {} the median rod position",
                  100 * std::max(below, above) / total, where),
      fmt::format(
          "The base model misfits on one half of the stroke (the rod {} its median position), "
          "and no catalog effect explains it. {}'s refit absorbs the misfit (dBIC {:+.1f}), but "
          "it acts alike wherever the rod is, and {:.0f} % of its gain is on that half: "
          "something acts at fixed rod positions (friction on a band of the screw, a load "
          "fixture), which the catalog lacks.",
          where, sc.c.effect, sc.c.delta_bic, 100 * std::max(below, above) / total)};
}

// The physical signature of the effect where it acts (low_speed_refusal, at_speed_refusal,
// stroke_refusal).
std::optional<Refusal> signature_refusal(const Context& x, const Screened& sc) {
  if (std::optional<Refusal> r = low_speed_refusal(x, sc)) return r;
  if (std::optional<Refusal> r = at_speed_refusal(x, sc)) return r;
  return stroke_refusal(x, sc);
}

// An effect is named only when its gain carries over to data its refit did not see
// (held_out_prediction.h): refitted on all time spans of the recording but one, it predicts the
// span held out better than the model refitted without it, in the median over the spans. The whole
// recording's dBIC rewards any candidate that absorbs a structural misfit or the noise where it
// is fitted.
// The median one-step held-out gain a candidate must reach at these recordings' speed rate
// (ExplainOptions::min_one_step_held_out_gain, scaled above one_step_gain_rate_hz).
double one_step_gain_threshold(const Context& x) {
  const double s = std::min(1.0, x.o.one_step_gain_rate_hz / slowest_speed_rate(x.recordings));
  return x.o.min_one_step_held_out_gain * s * s;
}

std::optional<Refusal> held_out_refusal(const Context& x, Screened& sc) {
  const Effect& e = find_effect(sc.c.effect);
  const std::vector<std::string>& group = refit_group(sc.c.effect);
  const bool thermal = &group == &kThermalGroup;
  const EmaModel with = with_shape(x.model, e, sc.shape);
  const IdentificationOptions without_fit = refit_options(x.o, x.model, group, {});
  HeldOutOptions ho = x.o.held_out;
  if (e.traits().depends_on_rotor_angle) ho.horizon_s = 0;
  const HeldOutPrediction h = held_out_prediction(
      x.model, &without_fit, with, refit_options(x.o, with, group, refitted_of(e)), x.recordings,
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
  const bool one_step = ho.horizon_s == 0;
  const std::string evidence = fmt::format(
      "; refitted on all but one of {} time spans, it predicts the span held out ({}) {:.1f} % "
      "{} in squared error, the median over the spans ({})",
      h.folds.size(), predicted, 100 * std::abs(h.gain()), h.gain() > 0 ? "better" : "worse",
      fmt::join(folds, ", "));
  const double threshold = one_step ? one_step_gain_threshold(x) : x.o.min_held_out_gain;
  if (h.improves(threshold)) {
    sc.c.evidence += evidence;
    return std::nullopt;
  }
  return Refusal{
      sc.c.effect, evidence,
      fmt::format(
          "The base model misfits, and no catalog effect explains it on data its refit did not "
          "see. {}'s refit gains over the whole recording (dBIC {:+.1f}), but refitted on all "
          "but one of {} time spans it predicts the span held out ({}) no better than the model "
          "without it{} ({:+.1f} % of the squared error, the median over the spans: {}): its "
          "gain is the model's own misfit, or the noise, taken up where it was fitted.",
          sc.c.effect, sc.c.delta_bic, h.folds.size(), predicted,
          one_step ? fmt::format(" by {:.2g} % or more", 100 * threshold) : "", 100 * h.gain(),
          fmt::join(folds, ", "))};
}

}  // namespace

std::optional<LookAlike> look_alike(const Context& x, const Screened& named,
                                    const Screened& other) {
  if (&named == &other || other.kinematic || named.kinematic || !other.c.refitted ||
      !confirmed_on_resolved_rows(other.c, x.o) ||
      domain_of(named.c.effect) != domain_of(other.c.effect))
    return std::nullopt;
  const Effect& a = find_effect(named.c.effect);
  const Effect& b = find_effect(other.c.effect);
  const EmaModel both = with_shape(with_shape(x.model, a, named.shape), b, other.shape);
  std::vector<std::string> own = refitted_of(a);
  for (const std::string& p : refitted_of(b)) own.push_back(p);
  const IdentificationResult r = identify_parameters(
      both, x.prepared, refit_options(x.o, both, refit_group(named.c.effect), own));
  const double both_cost = r.summary.final_cost;
  LookAlike out{other.c.effect, delta_bic_of(x, other.cost_with - both_cost, named.refit_dof),
                delta_bic_of(x, named.cost_with - both_cost, other.refit_dof)};
  if (out.gain_of_named > x.o.min_delta_bic || out.gain_of_other > x.o.min_delta_bic)
    return std::nullopt;
  return out;
}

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

}  // namespace emadiag::explain_steps
