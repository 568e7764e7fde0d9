// Identification figures (issue 4), printed as a table: the base model from 60 s of 3 kHz data,
// exact derivatives vs finite differences, Gauss-Newton vs limited-memory Hessian. Writes the
// mechanics problem's data to DIR/identification_peer.csv and runs
// tests/bench/scipy_identification_peer.py on it. Times are the best of kRepeats runs.
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "datasets/scenarios.h"
#include "estimation/ema_identification.h"
#include "lib/io/recording_csv.h"

using namespace emadiag;

namespace {

Recording simulate(double seconds, bool warm) {
  Scenario s = parse_scenario("sine-spring-high-nominal");
  s.duration_s = s.onset_s = seconds;
  TestStandConfig c = scenario_config(s, 7);
  c.warm_start = warm;
  Recording r = simulate_recording(c);
  r.groups.resize(1);
  return r;
}

EmaModel perturbed(double factor) {
  EmaModel m;
  for (const char* n : {"torque_constant_Nm_A", "inertia_kg_m2", "viscous_friction_Nm_s_rad",
                        "winding_heat_capacity_J_K", "winding_thermal_resistance_K_W",
                        "nut_heat_capacity_J_K", "nut_thermal_resistance_K_W"})
    m.parameters().set_value(n, m.parameter(n) * factor);
  m.parameters().set_value("efficiency", 0.85);
  return m;
}

// One table row: the identification run kRepeats times (the same result each time), its best
// times, because a shared machine's noise only ever adds time: the solves' (Ipopt's, and the
// refits' without the outlying rows: what scipy's least_squares call is set against) and the
// whole identify_parameters call's (with the flags' checks).
constexpr int kRepeats = 5;
void row(const char* what, const EmaModel& start, const std::vector<Recording>& data,
         const IdentificationOptions& o) {
  IdentificationResult r;
  double best = 1e300;
  for (int k = 0; k < kRepeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    IdentificationResult again = identify_parameters(start, data, o);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (seconds < best) best = seconds;
    if (k == 0 || again.summary.seconds < r.summary.seconds) r = std::move(again);
  }
  fmt::print("| {} | {} | {} | {} / {} | {:.6g} | {:.4f} | {:.4f} / {:.4f} | {:.4f} |\n", what,
             r.summary.converged() ? "yes" : "no", r.summary.iterations, r.summary.cost_evaluations,
             r.summary.jacobian_evaluations, r.summary.final_cost, r.summary.seconds,
             r.summary.residual_seconds, r.summary.jacobian_seconds, best);
}

// Plain least squares: no input-noise term, every row kept; the problem scipy's least_squares
// solves too.
IdentificationOptions plain(IdentificationOptions o) {
  o.compensate_input_noise = false;
  o.outlier_sigma = 0.0;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const bool long_run = argc <= 2 || std::string(argv[2]) != "--skip-60s";
  fmt::print(
      "| run | converged | iterations | residual / Jacobian evaluations | final cost | seconds "
      "| of which in residuals / Jacobians | whole call, seconds "
      "|\n|---|---|---|---|---|---|---|---|\n");
  if (long_run) {
    const Recording r = simulate(60.0, false);
    IdentificationOptions o;
    o.fixed = {"winding_resistance_ohm"};
    row("base model, 60 s of 3 kHz (cold start), defaults, exact derivatives, Gauss-Newton",
        perturbed(1.2), {r}, o);
    IdentificationOptions fd = o;
    fd.solver.derivatives = Derivatives::kFiniteDifference;
    row("the same, finite-difference Jacobian (central)", perturbed(1.2), {r}, fd);
    row("the same, plain least squares (exact derivatives)", perturbed(1.2), {r}, plain(o));
  }
  // The mechanics alone: the temperature channels dropped, so that the problem is exactly the
  // peer's (no thermal residuals, no initial temperatures), by plain least squares as the peer's.
  Recording r = simulate(10.0, true);
  {
    RateGroup g(r.groups[0].sample_rate_hz(), 0.0);
    for (const Channel& c : r.groups[0].channels())
      if (c.name != "temp_motor" && c.name != "temp_nut") g.add(c);
    r.groups[0] = g;
  }
  const std::vector<std::string> mech{"screw_lead_m", "torque_constant_Nm_A", "inertia_kg_m2",
                                      "efficiency", "viscous_friction_Nm_s_rad"};
  const EmaModel start = perturbed(1.2);
  IdentificationOptions defaults;
  for (const Parameter& p : start.parameters().all())
    if (std::find(mech.begin(), mech.end(), p.name) == mech.end()) defaults.fixed.push_back(p.name);
  const IdentificationOptions o = plain(defaults);
  row("mechanics, 10 s, plain, exact derivatives, Gauss-Newton", start, {r}, o);
  IdentificationOptions fd = o;
  fd.solver.derivatives = Derivatives::kFiniteDifference;
  row("mechanics, 10 s, plain, finite differences, Gauss-Newton", start, {r}, fd);
  IdentificationOptions lbfgs = o;
  lbfgs.solver.hessian = HessianApproximation::kLimitedMemory;
  lbfgs.solver.max_iterations = 300;
  row("mechanics, 10 s, plain, exact derivatives, limited-memory Hessian", start, {r}, lbfgs);
  IdentificationOptions global = o;
  global.solver.global_start = true;
  row("mechanics, 10 s, plain, NLopt global start + Ipopt", start, {r}, global);
  row("mechanics, 10 s, defaults, exact derivatives, Gauss-Newton", start, {r}, defaults);
  // The peer, in the same run: scipy on the same 10 s (SI), its time set against ours above.
  write_rate_group_csv(dir + "/identification_peer.csv", r.groups[0], Metadata());
  fmt::print("\npeer data written to {}/identification_peer.csv\n", dir);
  const std::string cmd = std::string("/usr/bin/python3 ") + EMADIAG_SOURCE_DIR +
                          "/tests/bench/scipy_identification_peer.py " + dir +
                          "/identification_peer.csv";
  std::fflush(stdout);
  if (std::system(cmd.c_str()) != 0) fmt::print("(the scipy peer needs python3-scipy)\n");
}
