#include "workbench/explain.h"

#include <fmt/format.h>

#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/effective_fraction.h"
#include "workbench/explain_context.h"
#include "workbench/naming_checks.h"
#include "workbench/refit_confirmation.h"
#include "workbench/score_test.h"
#include "workbench/sensor_fault_check.h"
#include "workbench/showability.h"
#include "workbench/verdict_words.h"

namespace emadiag {

using namespace explain_steps;

namespace {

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
  // In the enum's order (explain.h).
  static constexpr std::string_view kNames[] = {"effect_missing", "sensor_fault", "model_off",
                                                "misfit_unexplained", "nothing_missing"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(VerdictKind::nothing_missing) + 1);
  return kNames[static_cast<std::size_t>(kind)];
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
  const PreparedRecordings prepared(recordings);
  out.comparison = compare_model(model, prepared, co);
  const ModelFit& f0 = out.comparison.fit;
  out.effective_fraction = effective_sample_fraction(lag1(f0));
  const Context x{
      model, recordings, prepared, o, f0, out.effective_fraction, static_cast<double>(f0.r.size())};

  std::vector<Screened> screened = screen_candidates(x);
  out.misfit_shapes = misfit_shapes_of(x);
  RefitsWithout without(x);
  // the rows where a refit's gain may be an artefact of the sampling (the same rows in every fit)
  const std::vector<Eigen::Index> unresolved_at = unresolved_rows(f0, prepared);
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
