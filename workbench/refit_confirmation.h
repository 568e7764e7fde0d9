#pragma once
// Step 2 of explain: the leaders of the screen refitted with their group, against the group
// refitted without them from the same start; their dBIC in all, on the resolved rows, away from
// the power flow's switch and at speed. Internal to explain.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimation/ema_identification.h"
#include "estimation/model_fit.h"
#include "lib/recording.h"
#include "workbench/explain.h"
#include "workbench/explain_context.h"

namespace emadiag::explain_steps {

// The speed and position rows (of any fit on these recordings: the row layout is the data's) whose
// one-step prediction spans a step where the current or the load jumps within a sample
// (unresolved_input_times). There the base model misses by tens of sigma, and an effect that is
// not in the truth can buy a large cost drop at exactly those rows.
std::vector<Eigen::Index> unresolved_rows(const ModelFit& f, const PreparedRecordings& prepared);

// A refit group's parameters refitted without any candidate, from the model's start, and the
// fit of that refit: each computed once, when first asked for.
class RefitsWithout {
 public:
  explicit RefitsWithout(const Context& x) : x_(x) {}
  const IdentificationResult& result(const std::vector<std::string>& group) {
    auto it = results_.find(&group);
    if (it == results_.end())
      it = results_
               .emplace(&group, identify_parameters(x_.model, x_.prepared,
                                                    refit_options(x_.o, x_.model, group, {})))
               .first;
    return it->second;
  }
  const ModelFit& fit(const std::vector<std::string>& group) {
    auto it = fits_.find(&group);
    if (it == fits_.end())
      it = fits_
               .emplace(&group, evaluate_model_fit(result(group).model, x_.prepared, {},
                                                   x_.o.identification, &x_.model))
               .first;
    return it->second;
  }

 private:
  const Context& x_;
  std::map<const std::vector<std::string>*, IdentificationResult> results_;
  std::map<const std::vector<std::string>*, ModelFit> fits_;
};

// How far off the model's own parameters are here: the share of the speed and position cost
// that refitting the mechanical group alone removes (on those rows: the refit also refits the
// initial temperatures, which a step in a thermometer would credit to it), away from the rows in
// `unresolved_at` (sorted): a start from rest at 1 kHz misses by 97 sigma in one row, and the
// refit bought half the cost there on nominal recordings.
double base_refit_gain(const Context& x, RefitsWithout& without,
                       const std::vector<Eigen::Index>& unresolved_at);

// Confirms the leaders significant at p_screen, at most `refits` of them, skipping those whose
// screen (the refit's first-order cost drop: 2 f d_e >= dBIC to first order) is far below a
// confirmed leader's dBIC; then orders refitted candidates by dBIC on the resolved rows (the
// naming order) ahead of the rest by screen.
void confirm_leaders(const Context& x, std::vector<Screened>& screened, RefitsWithout& without,
                     const std::vector<Eigen::Index>& unresolved_at);

}  // namespace emadiag::explain_steps
