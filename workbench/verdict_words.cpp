#include "workbench/verdict_words.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "lib/model/effects_catalog.h"
#include "workbench/explain_context.h"
#include "workbench/naming_checks.h"
#include "workbench/sensor_fault_check.h"

namespace emadiag::explain_steps {

namespace {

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

// A named effect that acts near the speed reversals (low-speed friction, dry friction under a
// load opposing the motion, a back-driven efficiency) on a model whose power flow's switch is the
// base's fixed 1 W one: a rig's switch of its own (the foreign stand's 5 W tanh) is taken up by
// such an effect's refit, and only a refit with the switch fitted tells them apart (on the
// foreign stand's nominal sine under a constant load, Stribeck friction at dBIC +60 with the
// fixed switch, none once identify fitted it).
std::string fixed_switch_caution(const Context& x, const Screened& named) {
  const Effect& e = find_effect(named.c.effect);
  const EffectTraits t = e.traits();
  if (x.model.has_effect("power_flow_switch") || named.kinematic ||
      !(t.acts_at_low_speed_only || t.mimics_efficiency_under_opposing_load ||
        t.needs_back_driven_power))
    return "";
  return fmt::format(
      " Caution: the model's power flow switch between driving and back-driven is the base "
      "model's fixed one (1 W wide); near the reversals under load a rig's switch of another "
      "width looks like {}. On a rig of your own, fit the switch first (emadiag identify --add "
      "power_flow_switch, doc/model.md) and ask again.",
      named.c.effect);
}

}  // namespace

// The shapes explain chose from a grid of several and the fit holds
// (CandidateEffect::chosen_shape).
std::map<std::string, double> chosen_shapes(const Effect& e, const std::vector<double>& shape) {
  std::map<std::string, double> out;
  for (const auto& [s, v] : shape_values(e, shape))
    if (s->refit_grid.size() > 1 && !s->fitted_by_identification) out[std::string(s->name)] = v;
  return out;
}

// e.g. " at 24 cogging_periods_per_rev": a period count the user's motor must have (the lcm of
// its slots and poles) for the name to make sense; empty when no shape was chosen.
std::string chosen_shape_words(const std::map<std::string, double>& shape) {
  std::vector<std::string> out;
  for (const auto& [name, value] : shape) out.push_back(fmt::format("{:g} {}", value, name));
  return out.empty() ? std::string() : fmt::format(" at {}", fmt::join(out, ", "));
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
  if (c.refitted) {
    c.chosen_shape = chosen_shapes(e, sc.shape);
    c.evidence += fmt::format(
        "; refitted{}, it removes {:.1f} % of the weighted residual "
        "variance (dBIC {:+.1f})",
        chosen_shape_words(c.chosen_shape), 100 * c.explained_fraction, c.delta_bic);
  }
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
  for (const std::string& w : x.prepared.input_resolution_warnings())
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
  v += fixed_switch_caution(x, refit_of);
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

std::vector<MisfitShape> misfit_shapes_of(const Context& x) {
  const ModelFit f =
      evaluate_model_fit(x.model, x.prepared, base_columns(x.model, x.f0, x.o.identification.fixed),
                         x.o.identification);
  const double rate = slowest_speed_rate(x.recordings);
  if (!(rate > 0)) return {};
  return screen_misfit_shapes(f, x.f, x.model.parameter("inertia_kg_m2"), 1.0 / rate);
}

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

}  // namespace emadiag::explain_steps
