// explain's refit statistic on nominal recordings (nothing missing), with and without the
// input-noise term in the refits (doc/decisions.md §54). Every catalog candidate is refitted,
// whatever its screen, and 2 f (cost_without - cost_with) = dBIC + dof ln(f n) is printed per
// candidate, then summarized per mode against chi-bar-square: under "nothing is missing" it
// should be about chi2_dof (half of it at zero for an effect bounded at zero), not a gain that
// grows with the recording. Not a test: a study of the significance test (minutes).
//   explain_null_distribution [--cold-step T:F] SECONDS "SEEDS" CONDITION...
//   e.g. explain_null_distribution 10 "1 2 3 4" sine-spring-high sine-constant-low
// --cold-step T:F starts the stand cold and multiplies the load by F from T s on (the 240 s
// warm-up of doc/workbench.md: --cold-step 120:0.5 240 "1 2" sine-spring-high). Backlash is left
// out: it is confirmed on the kinematic parity, another residual with its own f and n.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/scenarios.h"
#include "datasets/test_stand.h"
#include "estimation/model_fit.h"
#include "lib/error.h"
#include "workbench/explain.h"

using namespace emadiag;

namespace {

struct Refit {
  std::string recording, effect;
  int dof = 0;
  double statistic = 0;  ///< 2 f drop
};

/// Each refitted candidate's 2 f drop on `r` (every candidate confirmed by refitting).
std::vector<Refit> refit_statistics(const Recording& r, const std::string& name, bool compensated) {
  ExplainOptions o;
  o.p_screen = 1.0;   // refit whatever the screen says
  o.refits = 100;     // every candidate
  o.outscored = 0.0;  // none skipped for a confirmed leader's dBIC
  o.compensated_refits = compensated;
  const Explanation x = explain_residual(EmaModel(), {r}, o);
  const double n =
      static_cast<double>(evaluate_model_fit(EmaModel(), {r}, {}, o.identification).rows.size());
  const double ln_fn = std::log(std::max(2.0, x.effective_fraction * n));
  std::vector<Refit> out;
  for (const CandidateEffect& c : x.candidates)
    if (c.refitted && c.effect != "backlash")
      out.push_back({name, c.effect, c.dof, c.delta_bic + c.dof * ln_fn});
  return out;
}

void summarize(const std::string& mode, std::vector<Refit> v) {
  if (v.empty()) return;
  double mean = 0;
  for (const Refit& f : v) mean += f.statistic / static_cast<double>(v.size());
  const auto above = [&](double t) {
    return std::count_if(v.begin(), v.end(), [t](const Refit& f) { return f.statistic > t; });
  };
  fmt::print(
      "{}: {} refits, {} without gain; mean 2f drop {:.2f}; above 3.84: {}, 6.63: {}, 10.83: {} "
      "(chi-bar-square, 1 dof: mean 0.5, 2.5 %, 0.5 %, 0.05 %)\n",
      mode, v.size(),
      std::count_if(v.begin(), v.end(), [](const Refit& f) { return f.statistic < 1e-3; }), mean,
      above(3.84), above(6.63), above(10.83));
  std::sort(v.begin(), v.end(),
            [](const Refit& a, const Refit& b) { return a.statistic > b.statistic; });
  for (std::size_t k = 0; k < std::min<std::size_t>(5, v.size()); ++k)
    fmt::print("  {} {} ({} dof): {:.1f}\n", v[k].recording, v[k].effect, v[k].dof, v[k].statistic);
}

}  // namespace

int main(int argc, char** argv) try {
  std::optional<LoadStep> step;
  int first = 1;
  if (argc > 2 && std::string(argv[1]) == "--cold-step") {
    const std::string t = argv[2];
    const auto colon = t.find(':');
    if (colon == std::string::npos) throw InputError("--cold-step: expected T:F, got " + t);
    step = LoadStep{std::atof(t.substr(0, colon).c_str()), std::atof(t.substr(colon + 1).c_str())};
    first = 3;
  }
  if (argc < first + 3) {
    fmt::print(stderr, "usage: {} [--cold-step T:F] SECONDS \"SEEDS\" CONDITION...\n", argv[0]);
    return 2;
  }
  const double seconds = std::atof(argv[first]);
  std::vector<std::uint64_t> seeds;
  std::istringstream in(argv[first + 1]);
  for (std::uint64_t s; in >> s;) seeds.push_back(s);
  std::map<std::string, std::vector<Refit>> by_mode;
  for (int a = first + 2; a < argc; ++a)
    for (std::uint64_t seed : seeds) {
      Scenario s = parse_scenario(std::string(argv[a]) + "-nominal");
      s.duration_s = seconds, s.onset_s = seconds / 2;
      TestStandConfig config = scenario_config(s, seed);
      if (step) config.warm_start = false, config.load_step = step;
      const Recording r = simulate_recording(config);
      const std::string name = fmt::format("{}.{}", argv[a], seed);
      for (bool compensated : {true, false})
        for (const Refit& f : refit_statistics(r, name, compensated)) {
          fmt::print("{} {} {} ({} dof): 2f drop {:.3f}\n", name,
                     compensated ? "compensated" : "plain", f.effect, f.dof, f.statistic);
          by_mode[compensated ? "compensated" : "plain"].push_back(f);
        }
    }
  for (const auto& [mode, v] : by_mode) summarize(mode, v);
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "explain_null_distribution: {}\n", e.what());
  return 1;
}
