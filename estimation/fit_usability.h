#pragma once
// Whether an identification can be used, and why not: the verdict identify prints, writes as
// `usable` and `cautions` in its JSON, and acts on (doc/identification.md).
//
// A fit is unusable when it did not converge, or when a free parameter
//   - sits at a bound of its range (within bound_tolerance of the range): the optimum lies outside
//     it, or nothing in the data pulls the parameter inward;
//   - has a standard error above max_relative_stderr of its value (default 100 %; for a
//     parameter of either sign, an offset that may rightly be near 0, also above that share of
//     1e-3 of its range), or a standard error of exactly zero or not finite: the data do not say
//     what it is;
//   - is correlated beyond max_correlation (default 0.99) with another free parameter: the
//     recording cannot separate them, and each value means nothing alone.
// The reasons name their parameters; the others' values stand (on a 20 s warm-stand recording
// the thermal block is such: the winding's resistance, the nut's thermal resistance and the
// ambient temperature correlated beyond 0.999, the mechanics determined). Cautions that leave the
// fit usable: parameters held because the recordings cannot determine
// them, rows left out as outlying, a standard error between the per-parameter flag
// (IdentificationOptions::max_relative_stderr, 20 %) and this bound.
#include <string>
#include <vector>

namespace emadiag {

struct IdentificationResult;

struct FitUsabilityOptions {
  double max_relative_stderr = 1.0;
  double max_correlation = 0.99;
  double bound_tolerance = 1e-4;
};

struct FitUsability {
  bool usable = false;
  /// The free parameters a reason names (sorted, each once): the others' values stand.
  std::vector<std::string> undetermined;
  /// Why not (when unusable), then what the user should know anyway, as sentences.
  std::vector<std::string> cautions;
};

FitUsability assess_fit_usability(const IdentificationResult& result,
                                  const FitUsabilityOptions& options = {});

}  // namespace emadiag
