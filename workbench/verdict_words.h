#pragma once
// The candidates' evidence and explain's verdicts in words, rendered from the values the steps
// computed. Internal to explain.
#include <string>
#include <vector>

#include "lib/model/ema_model.h"
#include "workbench/explain.h"
#include "workbench/explain_context.h"
#include "workbench/sensor_fault_check.h"

namespace emadiag::explain_steps {

/// Where the speed residual is largest, by regime, in words (empty when it is nowhere).
std::string regime_evidence(const Comparison& c);

// The evidence of a candidate in words. A candidate this recording cannot show (its cannot_show
// reason from the screen, or mostly absorbed by the model's own parameters and not confirmed by
// its refit on the rows the one-step prediction resolves) is said so, and its name and the
// excitation it needs go into `hidden`. Mostly absorbed but confirmed by the refit (against the
// model's own parameters refitted from the same start): what survives is real.
void describe(const Context& x, Screened& sc, const std::string& where,
              std::vector<std::string>& hidden);

// 3. The verdict naming c, with the cautions this recording calls for: inputs that jump within a
// sample, a slow speed rate (except for a candidate tested on the kinematic parity), and a
// runner-up whose signature this recording cannot tell from c's.
std::string named_verdict(const Context& x, const Screened& refit_of, const LeadChannel& l,
                          const LeadAccount& a, const std::vector<Screened>& screened);

// The verdict when one sensor carries the residual alone and no effect accounts for it.
std::string sensor_fault_verdict(const LeadChannel& l, const CandidateEffect* best,
                                 const LeadAccount& a);

// The verdict when nothing is named: the best candidate's figures, why it falls short, and the
// effects this recording could not show.
std::string nothing_missing_verdict(const Context& x, const std::vector<CandidateEffect>& cands,
                                    const std::vector<std::string>& hidden);

// The dictionary of torque shapes (misfit_shapes.h) against the model's own sensitivities.
std::vector<MisfitShape> misfit_shapes_of(const Context& x);

// The significant shapes in words (at most two), for a verdict that names no catalog effect.
std::string misfit_words(const Context& x, const std::vector<MisfitShape>& shapes);

// The look-alikes of the named effect (look_alike), into the explanation and its verdict.
void add_look_alikes(const Context& x, const Screened& best, const std::vector<Screened>& screened,
                     Explanation& out);

}  // namespace emadiag::explain_steps
