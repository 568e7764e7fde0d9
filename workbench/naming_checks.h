#pragma once
// Step 3 of explain: what a confirmed candidate must pass before it is named (its physical
// signature where it acts, its gain on held-out spans), and the look-alikes the recording cannot
// tell it from. Internal to explain.
#include <optional>
#include <string>
#include <vector>

#include "workbench/explain.h"
#include "workbench/explain_context.h"

namespace emadiag::explain_steps {

// Two confirmed candidates this recording cannot tell apart: refitted together (from the same
// start, each at its refit's shape), neither gains dBIC above min_delta_bic over the other refitted
// alone. On the foreign stand's spring-load sine (20 s) Coulomb friction, Stribeck friction and
// churning drag each absorb the others with the viscous friction and the efficiency refitted (the
// friction curve's shape over the speeds a sine visits), and which one explain named followed the
// noise: hidden Stribeck friction was named churning drag in 9 of 27 cases, hidden Coulomb friction
// in 3.
struct LookAlike {
  std::string effect;
  double gain_of_named = 0, gain_of_other = 0;  // dBIC of each given the other
};

/// `other` as a look-alike of `named` (above), or nothing.
std::optional<LookAlike> look_alike(const Context& x, const Screened& named, const Screened& other);

// The first candidate, in naming order (confirm_leaders), confirmed on the resolved rows whose
// physical signature holds where it acts and whose gain holds on held-out spans (the first
// ExplainOptions::held_out_tests of them are tested), and the candidates refused on the way.
struct Naming {
  const Screened* best = nullptr;
  std::vector<Refusal> refused;
};

/// The first candidate named, and those refused before it (above).
Naming first_named(const Context& x, std::vector<Screened>& screened);

}  // namespace emadiag::explain_steps
