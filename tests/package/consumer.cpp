// Simulates 3 s of the test stand with a cogging torque in the truth and compares the base model
// with it: the outside project's use of emadiag::datasets and emadiag::workbench. Prints the
// speed's one-step fit and exits 0 when it is that of a near-right model (above 99 %).
#include <cstdio>

#include "datasets/scenarios.h"
#include "workbench/compare.h"

int main() {
  emadiag::Scenario s = emadiag::parse_scenario("sine-spring-high-nominal");
  s.duration_s = 3.0;
  s.onset_s = 3.0;
  emadiag::Recording r =
      emadiag::simulate_recording(emadiag::scenario_config(s, 1, {"cogging_torque"}));
  r.groups.resize(1);
  const emadiag::Comparison c = emadiag::compare_model(emadiag::EmaModel(), {r});
  for (const emadiag::ChannelComparison& ch : c.channels)
    if (ch.channel == "velocity") {
      std::printf("velocity fit %.3f %%\n", ch.fit_percent);
      return ch.fit_percent > 99.0 ? 0 : 1;
    }
  return 1;
}
