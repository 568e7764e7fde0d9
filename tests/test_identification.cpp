// Identification of the EMA model: exact derivatives, recovery of known parameters from simulated
// data, flags when the data cannot tell, failure paths, and units/rates from elsewhere.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "datasets/scenarios.h"
#include "estimation/ema_identification.h"
#include "estimation/fit_usability.h"
#include "estimation/model_fit.h"
#include "lib/io/recording_csv.h"
#include "lib/numerics/noise_sigma.h"
#include "lib/random.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

const std::vector<std::string> kMechanics{"screw_lead_m", "torque_constant_Nm_A", "inertia_kg_m2",
                                          "efficiency", "viscous_friction_Nm_s_rad"};

// The stand running `scenario` for `seconds` (its fault, if any, never starting).
TestStandConfig stand(const std::string& scenario, double seconds,
                      const std::vector<std::string>& truth_effects = {}, std::uint64_t seed = 7) {
  Scenario s = parse_scenario(scenario);
  s.duration_s = seconds;
  s.onset_s = seconds;
  return scenario_config(s, seed, truth_effects);
}

// The stand's recording, its slow group only (identification reads that one).
Recording slow_group_of(const TestStandConfig& c) {
  Recording r = simulate_recording(c);
  r.groups.resize(1);
  return r;
}

Recording simulate(const std::string& scenario, double seconds,
                   const std::vector<std::string>& truth_effects = {}, bool warm = true,
                   std::uint64_t seed = 7) {
  TestStandConfig c = stand(scenario, seconds, truth_effects, seed);
  c.warm_start = warm;
  return slow_group_of(c);
}

// Everything but `free` held fixed.
IdentificationOptions fitting_only(const EmaModel& m, const std::vector<std::string>& free) {
  IdentificationOptions o;
  for (const Parameter& p : m.parameters().all())
    if (std::find(free.begin(), free.end(), p.name) == free.end()) o.fixed.push_back(p.name);
  return o;
}

// The base model's input-noise term counts the steps outside the power-flow blend instead of
// evaluating them one by one; a model with an effect that leaves the gains alone (Coulomb friction,
// held at 0) takes the step-by-step path. The two must give the same gradient.
TEST(Identification, TheBaseModelsInputNoiseTermEqualsTheStepByStepOne) {
  const Recording r = simulate("sine-spring-high-nominal", 2.0, {}, false);
  EmaModel base, with_effect({"coulomb_friction"});
  for (EmaModel* m : {&base, &with_effect}) {
    m->parameters().set_value("inertia_kg_m2", 2.4e-4);
    m->parameters().set_value("efficiency", 0.85);
  }
  with_effect.parameters().set_value("coulomb_friction_Nm", 0.0);
  IdentificationOptions o;
  o.fixed = {"winding_resistance_ohm"};
  const DerivativeCheck a = check_identification_derivatives(base, {r}, o);
  o.fixed.push_back("coulomb_friction_Nm");
  const DerivativeCheck b = check_identification_derivatives(with_effect, {r}, o);
  std::printf("term gradient: largest entry %.12g (counted) and %.12g (step by step)\n",
              a.max_term_gradient_entry, b.max_term_gradient_entry);
  EXPECT_GT(a.max_term_gradient_entry, 0.0);
  EXPECT_NEAR(a.max_term_gradient_entry, b.max_term_gradient_entry,
              1e-10 * b.max_term_gradient_entry);
  EXPECT_LE(a.max_term_gradient_difference, 1e-5 * a.max_term_gradient_entry);
}

TEST(Identification, ExactDerivativesMatchFiniteDifferences) {
  const Recording r = simulate("sine-spring-high-nominal", 1.0, {"coulomb_friction"}, false);
  EmaModel m({"coulomb_friction"});
  m.parameters().set_value("inertia_kg_m2", 2.4e-4);  // away from the optimum
  m.parameters().set_value("efficiency", 0.85);
  IdentificationOptions o;
  o.fixed = {"winding_resistance_ohm"};
  const DerivativeCheck c = check_identification_derivatives(m, {r}, o);
  std::printf("derivative check: %d x %d, max |exact - fd| %.3e of max entry %.3e\n", c.rows,
              c.columns, c.max_abs_difference, c.max_abs_entry);
  EXPECT_EQ(c.columns, 13);  // 10 free base parameters, coulomb friction, 2 initial temperatures
  EXPECT_LT(c.max_abs_difference, 1e-5 * c.max_abs_entry);
  EXPECT_LT(c.max_normal_matrix_difference, 1e-12 * c.max_normal_matrix_entry);
}

// The bias compensation's term (EmaOutputError::cost_term) differentiated exactly, through the
// power-flow blend of an aiding load and with the effects that change the input gains.
TEST(Identification, TheInputNoiseTermsGradientMatchesFiniteDifferences) {
  const std::vector<std::string> effects{"coulomb_friction", "efficiency_asymmetry"};
  const Recording r = simulate("sine-spring-high-nominal", 1.0, effects, false);
  EmaModel m(effects);
  m.parameters().set_value("inertia_kg_m2", 2.4e-4);
  m.parameters().set_value("backdrive_efficiency", 0.75);
  IdentificationOptions o;
  o.compensate_input_noise = true;
  const DerivativeCheck c = check_identification_derivatives(m, {r}, o);
  std::printf("cost term gradient: max |exact - fd| %.3e of max entry %.3e\n",
              c.max_term_gradient_difference, c.max_term_gradient_entry);
  EXPECT_GT(c.max_term_gradient_entry, 0.0);
  EXPECT_LT(c.max_term_gradient_difference, 1e-6 * c.max_term_gradient_entry);
}

// The mechanical rows are differentiated in the mechanical parameters alone (the thermal-only
// ones cannot move them): checked with the thermal effects in the model. (Projected segments use
// Kaufman's approximate Jacobian, which finite differences do not reproduce.)
TEST(Identification, ExactDerivativesMatchFiniteDifferencesWithThermalEffects) {
  const std::vector<std::string> effects{"coulomb_friction", "winding_resistance_temperature",
                                         "thermal_coupling"};
  const Recording r = simulate("sine-spring-high-nominal", 1.0, effects, false);
  EmaModel m(effects);
  m.parameters().set_value("inertia_kg_m2", 2.4e-4);
  m.parameters().set_value("nut_heat_capacity_J_K", 600.0);
  const DerivativeCheck c = check_identification_derivatives(m, {r}, {});
  std::printf("derivative check: %d x %d, max |exact - fd| %.3e of max entry %.3e\n", c.rows,
              c.columns, c.max_abs_difference, c.max_abs_entry);
  EXPECT_EQ(c.columns, 16);  // 11 base parameters, 3 of the effects, 2 initial temperatures
  EXPECT_LT(c.max_abs_difference, 1e-5 * c.max_abs_entry);
  EXPECT_LT(c.max_normal_matrix_difference, 1e-12 * c.max_normal_matrix_entry);
}

// The base model's rows are computed four segments (and four samples of each thermal block) at a
// time; a model with an effect goes one by one. With the effect at zero both must give the same
// residuals and Jacobian. 1.0011 s leaves a segment over; 0.01 s blocks (30 samples) leave
// samples over in each group of four.
TEST(Identification, FourLaneRowsEqualTheOneByOneRows) {
  const Recording r = simulate("sine-spring-high-nominal", 1.0011, {}, false);
  EmaModel with_zero_effect({"coulomb_friction"});
  with_zero_effect.parameters().set_value("coulomb_friction_Nm", 0.0);
  IdentificationOptions o;
  o.thermal_step_s = 0.01;
  const std::vector<std::string> columns{
      "screw_lead_m", "torque_constant_Nm_A",      "inertia_kg_m2",
      "efficiency",   "viscous_friction_Nm_s_rad", "nut_heat_capacity_J_K"};
  const ModelFit lanes = evaluate_model_fit(EmaModel(), {r}, columns, o);
  const ModelFit one_by_one = evaluate_model_fit(with_zero_effect, {r}, columns, o);
  ASSERT_EQ(lanes.r.size(), one_by_one.r.size());
  ASSERT_EQ(lanes.J.cols(), one_by_one.J.cols());
  const double r_difference = (lanes.r - one_by_one.r).cwiseAbs().maxCoeff();
  const double J_difference = (lanes.J - one_by_one.J).cwiseAbs().maxCoeff();
  std::printf("max |r| %.3e, difference %.3e; max |J| %.3e, difference %.3e\n",
              lanes.r.cwiseAbs().maxCoeff(), r_difference, lanes.J.cwiseAbs().maxCoeff(),
              J_difference);
  EXPECT_LT(r_difference, 1e-10 * lanes.r.cwiseAbs().maxCoeff());
  EXPECT_LT(J_difference, 1e-10 * lanes.J.cwiseAbs().maxCoeff());
}

TEST(Identification, ExactDerivativesOfTheBaseModelMatchFiniteDifferences) {
  const Recording r = simulate("sine-spring-high-nominal", 1.0011, {}, false);
  EmaModel m;
  m.parameters().set_value("inertia_kg_m2", 2.4e-4);
  m.parameters().set_value("efficiency", 0.85);
  const DerivativeCheck c = check_identification_derivatives(m, {r}, {});
  std::printf("derivative check: %d x %d, max |exact - fd| %.3e of max entry %.3e\n", c.rows,
              c.columns, c.max_abs_difference, c.max_abs_entry);
  EXPECT_EQ(c.columns, 13);  // 11 base parameters, 2 initial temperatures
  EXPECT_LT(c.max_abs_difference, 1e-5 * c.max_abs_entry);
  EXPECT_LT(c.max_normal_matrix_difference, 1e-12 * c.max_normal_matrix_entry);
}

TEST(Identification, RecoversTheMechanicsFrom20RandomStartsWithTheGlobalStart) {
  const Recording r = simulate("sine-spring-high-nominal", 10.0);
  const EmaModel truth;
  int successes = 0;
  for (int run = 0; run < 20; ++run) {
    Rng rng = Rng::derive(11, "start-" + std::to_string(run));
    EmaModel start;
    for (const std::string& n : kMechanics) {
      const Parameter* p = start.parameters().find(n);
      start.parameters().set_value(
          n, p->min > 0 ? std::exp(rng.uniform(std::log(p->min), std::log(p->max)))
                        : rng.uniform(p->min, p->max));
    }
    IdentificationOptions o = fitting_only(start, kMechanics);
    o.solver.global_start = true;
    o.solver.global_seed = static_cast<unsigned>(run + 1);
    const IdentificationResult res = identify_parameters(start, {r}, o);
    EXPECT_TRUE(res.held_undetermined.empty()) << "run " << run << ": from a start far off, "
                                               << res.held_undetermined.front() << " was held";
    bool ok = res.converged();
    for (const ParameterEstimate& e : res.parameters) {
      if (e.fixed) continue;
      const double t = truth.parameter(e.name);
      ok = ok && std::abs(e.value - t) <= 0.02 * t &&
           std::abs(e.value - t) <= 3.0 * e.standard_error;
    }
    successes += ok;
  }
  std::printf("recovered within 2 %% and 3 standard errors from %d of 20 random starts\n",
              successes);
  EXPECT_GE(successes, 18);
}

TEST(Identification, AcceptedGaussNewtonStepsCostOneJacobianPassEach) {
  // The benchmark's mechanics fit (doc/performance.md): 10 s, the five mechanical parameters from
  // 20 % off. Every full step is accepted, so every trial point's cost comes from the Jacobian
  // pass its acceptance needs anyway (least_squares.cpp): one pass per point, none residual-only.
  const Recording rec = simulate("sine-spring-high-nominal", 10.0);
  EmaModel start;
  for (const char* n : {"torque_constant_Nm_A", "inertia_kg_m2", "viscous_friction_Nm_s_rad"})
    start.parameters().set_value(n, 1.2 * start.parameter(n));
  start.parameters().set_value("efficiency", 0.85);
  IdentificationOptions o = fitting_only(start, kMechanics);
  o.outlier_sigma = 0.0;  // one solve: the refits without outlying rows are solves of their own
  const IdentificationResult res = identify_parameters(start, {rec}, o);
  ASSERT_TRUE(res.converged()) << res.summary.message;
  std::printf("%d iterations, %d residual-only and %d Jacobian passes\n", res.summary.iterations,
              res.summary.cost_evaluations, res.summary.jacobian_evaluations);
  EXPECT_EQ(res.summary.cost_evaluations, 0);
  EXPECT_EQ(res.summary.jacobian_evaluations, res.summary.iterations + 1);
}

TEST(Identification, CoulombFrictionRecoveredWithin5Percent) {
  EmaModel truth({"coulomb_friction"});
  truth.parameters().set_value("coulomb_friction_Nm", 0.2);
  // The simulator's truth has coulomb friction of 0.2 N m (its default is 0.05).
  TestStandConfig c = stand("sine-spring-high-nominal", 10.0);
  c.truth = truth;
  const Recording rec = slow_group_of(c);
  EmaModel start({"coulomb_friction"});  // the effect at its default, 0.05 N m
  std::vector<std::string> free = kMechanics;
  free.push_back("coulomb_friction_Nm");
  const IdentificationResult res = identify_parameters(start, {rec}, fitting_only(start, free));
  ASSERT_TRUE(res.converged()) << res.summary.message;
  const double tc = res.model.parameter("coulomb_friction_Nm");
  std::printf("coulomb friction: %.5f N m (truth 0.2)\n", tc);
  EXPECT_NEAR(tc, 0.2, 0.05 * 0.2);
  std::printf("viscous friction: %.6g (truth 0.001)\n",
              res.model.parameter("viscous_friction_Nm_s_rad"));
}

TEST(Identification, ConstantSpeedCannotSeparateViscousFromCoulombAndSaysSo) {
  // Between two reversals of the triangle (0.6 - 1.4 s) the speed is constant: b omega and T_c
  // are one constant torque.
  Recording r = simulate("triangle-spring-high-nominal", 1.5, {"coulomb_friction"});
  RateGroup& g = r.groups[0];
  RateGroup cut(g.sample_rate_hz(), 0.6);
  for (const Channel& ch : g.channels())
    cut.add(Channel{ch.name, ch.unit,
                    std::vector<double>(ch.samples.begin() + 1800, ch.samples.begin() + 4200)});
  r.groups[0] = cut;
  const EmaModel start({"coulomb_friction"});
  IdentificationOptions o =
      fitting_only(start, {"viscous_friction_Nm_s_rad", "coulomb_friction_Nm"});
  // By default one of the two is held before the fit, and the note names the other.
  const IdentificationResult held = identify_parameters(start, {r}, o);
  ASSERT_EQ(held.held_undetermined.size(), 1u);
  std::string notes;
  for (const std::string& w : held.warnings) notes += w + "\n";
  std::printf("%s", notes.c_str());
  EXPECT_NE(notes.find("trading off against"), std::string::npos) << notes;
  EXPECT_NE(notes.find(held.held_undetermined[0] == "coulomb_friction_Nm"
                           ? "viscous_friction_Nm_s_rad (rho = "
                           : "coulomb_friction_Nm (rho = "),
            std::string::npos)
      << notes;
  // Fitted anyway, the estimates say so after the fit.
  o.hold_undetermined = false;
  const IdentificationResult res = identify_parameters(start, {r}, o);
  std::string all;
  for (const ParameterEstimate& e : res.parameters)
    for (const std::string& f : e.flags) all += e.name + ": " + f + "\n";
  for (const std::string& w : res.warnings) all += w + "\n";
  std::printf("%s", all.c_str());
  EXPECT_NE(all.find("viscous_friction_Nm_s_rad: correlated with coulomb_friction_Nm"),
            std::string::npos)
      << all;
  EXPECT_NE(
      all.find("viscous_friction_Nm_s_rad and coulomb_friction_Nm trade off against each other"),
      std::string::npos)
      << all;
}

// On a warm steady run the temperatures above ambient are the losses times the thermal
// resistances: both resistances up and the ambient down leave every reading where it was. The
// note names all three (it had named the two resistances "only together, as their ratio"), in
// the same words whatever the eigenvector's sign.
TEST(Identification, AThreeWayTradeOffIsNamedWhole) {
  const EmaModel start;
  IdentificationOptions o;
  o.fixed = {"winding_resistance_ohm"};
  o.hold_undetermined = false;  // the note after a fit of everything (held, see below)
  const IdentificationResult r =
      identify_parameters(start, {simulate("sine-spring-high-nominal", 20.0, {}, true, 1)}, o);
  ASSERT_TRUE(r.converged()) << r.summary.message;
  std::string all;
  for (const std::string& w : r.warnings) all += w + "\n";
  std::printf("%s", all.c_str());
  EXPECT_NE(all.find("winding_thermal_resistance_K_W, nut_thermal_resistance_K_W rising against "
                     "ambient_temperature_K falling leaves the fit unchanged"),
            std::string::npos)
      << all;
}

// Every parameter free on 12 s of a warm stand: the heat capacities barely act (the temperatures
// hardly move) and the thermal resistances trade off against the winding resistance and the
// ambient. Fitted anyway, Ipopt wandered along those flat directions to its iteration limit with
// the inertia 4 % off. Held before the fit, each with a note, the rest converges to the truth.
TEST(Identification, AWarmStandHoldsWhatItCannotDetermineAndFitsTheRest) {
  const EmaModel start;
  const Recording r = simulate("sine-spring-high-nominal", 12.0, {}, true, 1);
  IdentificationOptions o;
  o.hold_undetermined = false;
  ASSERT_FALSE(identify_parameters(start, {r}, o).converged());  // the case this test is about
  o.hold_undetermined = true;
  const IdentificationResult res = identify_parameters(start, {r}, o);
  ASSERT_TRUE(res.converged()) << res.summary.message;
  std::string notes;
  for (const std::string& w : res.warnings) notes += w + "\n";
  std::printf("%s", notes.c_str());
  const std::vector<std::string> thermal{
      "winding_resistance_ohm", "winding_heat_capacity_J_K",  "winding_thermal_resistance_K_W",
      "nut_heat_capacity_J_K",  "nut_thermal_resistance_K_W", "ambient_temperature_K"};
  ASSERT_GE(res.held_undetermined.size(), 2u);
  for (const std::string& h : res.held_undetermined) {
    EXPECT_TRUE(std::count(thermal.begin(), thermal.end(), h)) << h << " held";
    EXPECT_EQ(res.model.parameter(h), start.parameter(h)) << h;
    EXPECT_NE(notes.find(h + " held at its start"), std::string::npos) << h;
  }
  const EmaModel truth;
  for (const char* n : {"inertia_kg_m2", "efficiency", "viscous_friction_Nm_s_rad"}) {
    std::printf("%-26s %.6g (truth %.6g)\n", n, res.model.parameter(n), truth.parameter(n));
    EXPECT_NEAR(res.model.parameter(n), truth.parameter(n), 0.01 * truth.parameter(n)) << n;
  }
  // What it fits is determined: no estimate's standard error reaches its value.
  for (const ParameterEstimate& e : res.parameters)
    if (!e.fixed) {
      EXPECT_LT(e.standard_error, std::abs(e.value)) << e.name;
    }
}

// From a cold start the winding's temperature rise fixes R_w / C_w and R_w R_th, not the three
// apart: (R, C, R_th) -> (kR, kC, R_th / k) leaves every reading as it was, and the fit of all
// three stopped at the iteration limit. Holding one makes the rest converge, near the truth.
TEST(Identification, AColdStartIsIdentifiedWithTheWindingsScaleHeld) {
  TestStandConfig c = stand("sine-constant-high-nominal", 60.0, {}, 1);
  c.warm_start = false;
  const Recording r = slow_group_of(c);
  const EmaModel start;
  const IdentificationResult res = identify_parameters(start, {r}, IdentificationOptions{});
  ASSERT_TRUE(res.converged()) << res.summary.message;
  ASSERT_EQ(res.held_undetermined.size(), 1u);
  const std::vector<std::string> winding{"winding_resistance_ohm", "winding_heat_capacity_J_K",
                                         "winding_thermal_resistance_K_W"};
  EXPECT_TRUE(std::count(winding.begin(), winding.end(), res.held_undetermined[0]))
      << res.held_undetermined[0];
  const EmaModel truth;
  for (const Parameter& p : truth.parameters().all()) {
    if (p.name == "backlash_m" || p.name == "screw_lead_m") continue;
    const double v = res.model.parameter(p.name);
    std::printf("%-32s %.6g (truth %.6g)\n", p.name.c_str(), v, p.value);
    EXPECT_NEAR(v, p.value, 0.02 * std::abs(p.value)) << p.name;
  }
  // With R_w fixed instead, the flattest direction has every member rising: said in words.
  IdentificationOptions o;
  o.fixed = {"winding_resistance_ohm"};
  for (const std::string& w : identify_parameters(start, {r}, o).warnings) {
    std::printf("%s\n", w.c_str());
    EXPECT_EQ(w.find("against  falling"), std::string::npos) << w;
  }
}

// A parameter whose start is 0 is judged on 1e-3 of its range, not on its value: the recording
// that shows dry friction determines it, and it is fitted, not held.
TEST(Identification, AnEffectStartingAtZeroThatTheRecordingShowsIsFitted) {
  const Recording r = simulate("sine-spring-high-nominal", 5.0, {"coulomb_friction"});
  EmaModel start({"coulomb_friction"});
  start.parameters().set_value("coulomb_friction_Nm", 0.0);
  std::vector<std::string> free = kMechanics;
  free.push_back("coulomb_friction_Nm");
  const IdentificationResult res = identify_parameters(start, {r}, fitting_only(start, free));
  ASSERT_TRUE(res.converged()) << res.summary.message;
  for (const std::string& w : res.warnings) std::printf("%s\n", w.c_str());
  EXPECT_TRUE(res.held_undetermined.empty());
  EXPECT_NEAR(res.model.parameter("coulomb_friction_Nm"), 0.05, 0.1 * 0.05);
}

// Dry friction fitted on recordings that have none: the estimate wants to be near zero, and on
// some seeds below it. What is reported then lies inside the bounds (Ipopt can end a hair outside
// them) and says so, and the written model holds the same value.
TEST(Identification, AnEstimatePressedAgainstItsBoundIsReportedAtItAndFlagged) {
  const EmaModel start({"coulomb_friction"});
  std::vector<std::string> free = kMechanics;
  free.push_back("coulomb_friction_Nm");
  int at_bound = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const IdentificationResult r =
        identify_parameters(start, {simulate("sine-spring-high-nominal", 5.0, {}, true, seed)},
                            fitting_only(start, free));
    ASSERT_TRUE(r.converged()) << r.summary.message;
    const Parameter& spec =
        start.parameters().all()[start.parameters().index("coulomb_friction_Nm")];
    for (const ParameterEstimate& e : r.parameters) {
      if (e.name != "coulomb_friction_Nm") continue;
      std::printf("seed %d: coulomb_friction_Nm %.3g +- %.2g%s\n", static_cast<int>(seed), e.value,
                  e.standard_error, e.flags.empty() ? "" : ("  <- " + e.flags.front()).c_str());
      EXPECT_GE(e.value, spec.min);
      EXPECT_LE(e.value, spec.max);
      EXPECT_EQ(r.model.parameter(e.name), e.value);
      EXPECT_LT(e.value,
                0.03);  // three of its standard errors (about 0.006 N m) above the truth, 0
      const bool near =
          e.value - spec.min < IdentificationOptions{}.bound_tolerance * (spec.max - spec.min);
      const bool flagged = std::any_of(e.flags.begin(), e.flags.end(), [](const std::string& f) {
        return f.rfind("at its bound", 0) == 0;
      });
      EXPECT_EQ(near, flagged) << "seed " << seed;
      at_bound += near;
    }
  }
  EXPECT_GE(at_bound, 1);  // the case the test is about does occur
}

// The standard errors do not depend on which scale the best-determined column has. On 10 s of
// 6 kHz sine-spring-high with dry friction added, leaving out the two start-from-rest rows took
// the smallest eigenvalue of the magnitude-scaled J'J from 70 to 0.8, under 1e-12 of its largest
// (2e12: the nuisance initial temperatures, 300 K known to millikelvin), and every mechanical
// parameter was reported "not determined at all" (1e145). On the unit-diagonal J'J that
// direction is 0.0025 of the largest either way.
TEST(Identification, StandardErrorsDoNotHingeOnTheBestDeterminedColumn) {
  TestStandConfig c = stand("sine-spring-high-nominal", 10.0, {}, 1);
  c.slow_decimation = 4;
  const Recording r = slow_group_of(c);
  const EmaModel start({"coulomb_friction"});
  IdentificationOptions o =
      fitting_only(start, {"torque_constant_Nm_A", "inertia_kg_m2", "efficiency",
                           "viscous_friction_Nm_s_rad", "coulomb_friction_Nm"});
  const IdentificationResult with_rows_left_out = identify_parameters(start, {r}, o);
  o.outlier_sigma = 0.0;
  const IdentificationResult every_row = identify_parameters(start, {r}, o);
  ASSERT_TRUE(with_rows_left_out.converged() && every_row.converged());
  EXPECT_GT(with_rows_left_out.left_out_rows, 0);
  for (std::size_t j = 0; j < every_row.parameters.size(); ++j) {
    const ParameterEstimate &a = with_rows_left_out.parameters[j], &b = every_row.parameters[j];
    if (a.fixed) continue;
    std::printf("%-28s %.4g +- %.3g (rows left out) | %.4g +- %.3g (every row)\n", a.name.c_str(),
                a.value, a.standard_error, b.value, b.standard_error);
    EXPECT_NEAR(a.standard_error, b.standard_error, 0.1 * b.standard_error) << a.name;
    // 5 % of the value; dry friction, truly 0, to 0.01 N m (a fifth of the catalog's default)
    EXPECT_LT(a.standard_error, 0.05 * std::max(std::abs(a.value), 0.2)) << a.name;
  }
}

IdentificationResult identify_from_csv(int slow_decimation, bool paper_units,
                                       const std::string& tag) {
  TestStandConfig c = stand("sine-spring-high-nominal", 10.0);
  c.slow_decimation = slow_decimation;
  testing::TempDir dir(tag);
  CsvRecordingSink sink(dir.file(""), tag, test_stand_csv_formats(paper_units));
  simulate_test_stand(c, sink);
  const std::string text = testing::read_text(sink.paths()[0]);
  EXPECT_NE(text.find(paper_units ? "load_lbf" : "load_N"), std::string::npos);
  EXPECT_NE(text.find(paper_units ? "temp_nut_F" : "temp_nut_K"), std::string::npos);
  const Recording r = read_recording_csv({sink.paths()[0]});
  EXPECT_EQ(r.groups[0].sample_rate_hz(), 24000.0 / slow_decimation);
  const EmaModel start;
  IdentificationResult res = identify_parameters(start, {r}, fitting_only(start, kMechanics));
  EXPECT_TRUE(res.converged()) << res.summary.message;
  return res;
}

TEST(Identification, PaperUnitsIdentifyTheSameParametersAsSi) {
  // The same run written in SI and in degF / lbf / in: only the unit conversion (and the written
  // decimals) differ, so must the estimates hardly at all.
  const IdentificationResult si = identify_from_csv(8, false, "si");
  const IdentificationResult paper = identify_from_csv(8, true, "paper");
  for (const std::string& n : kMechanics) {
    const double a = si.model.parameter(n), b = paper.model.parameter(n),
                 t = EmaModel().parameter(n);
    std::printf("%-28s SI %.7g, paper units %.7g (truth %.6g)\n", n.c_str(), a, b, t);
    EXPECT_NEAR(b, a, 1e-3 * std::abs(a)) << n;
    EXPECT_NEAR(a, t, 0.02 * t) << n;
  }
}

// The flags that say an estimate is less certain than its standard error (not the ones that say
// two parameters cannot be told apart).
bool flagged_as_unreliable(const ParameterEstimate& e) {
  return std::any_of(e.flags.begin(), e.flags.end(), [](const std::string& f) {
    return f.find("rests on a few instants") != std::string::npos ||
           f.find("depends on which outlying rows are left out") != std::string::npos ||
           f.find("rests on the input-noise model") != std::string::npos;
  });
}

TEST(Identification, OtherRatesIdentifyTheMechanicsOrFlagTheInertiaOnSineSpring) {
  // 1, 2, 4, 6 (paper units) and 8 kHz; 3 kHz is the case above. The defaults (input-noise
  // compensation, outlying rows left out) hold the lead, torque constant, efficiency and viscous
  // friction to 2 % at every rate, and the inertia at 2 to 8 kHz. On a sine with a spring load
  // the acceleration is proportional to the load, so the inertia's information is in the start
  // from rest and the power-flow switches, the steps the samples resolve worst: at 1 kHz it comes
  // out +8.5 % and is flagged (as resting on the input-noise model; the 8-seed test below).
  for (const int decimation : {24, 12, 6, 4, 3}) {
    const double rate = 24000.0 / decimation;
    const IdentificationResult r =
        identify_from_csv(decimation, decimation == 4, fmt::format("rate{}", decimation));
    for (const ParameterEstimate& e : r.parameters) {
      if (e.fixed) continue;
      const double t = EmaModel().parameter(e.name);
      const bool flagged = flagged_as_unreliable(e);
      std::printf("%5.0f Hz  %-28s %.7g (truth %.6g, %+.2f %%)%s\n", rate, e.name.c_str(), e.value,
                  t, 100 * (e.value / t - 1), flagged ? "  flagged" : "");
      if (e.name == "inertia_kg_m2") {
        EXPECT_TRUE(flagged || std::abs(e.value - t) <= 0.02 * t) << rate << " Hz";
      } else if (std::find(kMechanics.begin(), kMechanics.end(), e.name) != kMechanics.end()) {
        EXPECT_NEAR(e.value, t, 0.02 * t) << e.name << " at " << rate << " Hz";
        EXPECT_FALSE(flagged) << e.name << " at " << rate << " Hz";
      }
    }
  }
}

// Sine-spring at 1 and 2 kHz over 8 seeds: the inertia scatters (+4 to +50 % on some seeds, 3-12
// standard errors) where the input-noise compensation cancels much of its information; every
// estimate is within 2 % of the truth or flagged, and the other four parameters within 2 %.
TEST(Identification, AtOneAndTwoKilohertzTheInertiaOnSineSpringIsRightOrFlagged) {
  const EmaModel start;
  int flagged = 0, within = 0;
  for (const int decimation : {24, 12}) {
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      TestStandConfig c = stand("sine-spring-high-nominal", 10.0, {}, seed);
      c.slow_decimation = decimation;
      const IdentificationResult r =
          identify_parameters(start, {slow_group_of(c)}, fitting_only(start, kMechanics));
      ASSERT_TRUE(r.converged()) << r.summary.message;
      for (const ParameterEstimate& e : r.parameters) {
        if (e.fixed) continue;
        const double t = start.parameter(e.name);
        const bool right = std::abs(e.value - t) <= 0.02 * t;
        if (e.name != "inertia_kg_m2") {
          EXPECT_TRUE(right) << e.name << " seed " << seed << " at " << 24000 / decimation;
          continue;
        }
        std::printf("%5d Hz seed %d: inertia %+6.2f %% (%4.1f standard errors)%s\n",
                    24000 / decimation, static_cast<int>(seed), 100 * (e.value / t - 1),
                    (e.value - t) / e.standard_error, flagged_as_unreliable(e) ? "  flagged" : "");
        EXPECT_TRUE(right || flagged_as_unreliable(e))
            << "seed " << seed << " at " << 24000 / decimation << " Hz";
        flagged += flagged_as_unreliable(e);
        within += right;
      }
    }
  }
  std::printf("inertia: %d of 16 within 2 %%, %d of 16 flagged\n", within, flagged);
  EXPECT_GE(within, 4);  // some seeds do pin it down at these rates
}

// On sine-constant-high (the load a square wave, the acceleration a sine: the inertia is in the
// bulk of the rows) every mechanical parameter comes within 2 % at 1, 4 and 10 kHz with the
// defaults, and the inertia unflagged (the lead and the torque constant are flagged as
// correlated at 4 and 10 kHz: only their ratio is sharp). Plain least squares (no compensation,
// every row kept) at 4 kHz puts the inertia 4.4 % high, the current's and load's noise (errors in
// variables): what the compensation removes.
TEST(Identification, OtherRatesIdentifyTheSameMechanicsOnSineConstant) {
  const auto identify = [](double fast_hz, int decimation, bool remedies) {
    TestStandConfig c = stand("sine-constant-high-nominal", 10.0);
    c.fast_rate_hz = fast_hz;
    c.slow_decimation = decimation;
    const Recording r = slow_group_of(c);
    const EmaModel start;
    IdentificationOptions o = fitting_only(start, kMechanics);
    if (!remedies) o.compensate_input_noise = false, o.outlier_sigma = 0.0;
    return identify_parameters(start, {r}, o);
  };
  for (const auto& [fast, decimation] :
       std::vector<std::pair<double, int>>{{24000.0, 24}, {24000.0, 6}, {20000.0, 2}}) {
    const IdentificationResult res = identify(fast, decimation, true);
    ASSERT_TRUE(res.converged()) << res.summary.message;
    for (const ParameterEstimate& e : res.parameters) {
      if (e.fixed) continue;
      const double t = EmaModel().parameter(e.name);
      std::printf("%5.0f Hz  %-28s %+.2f %%  (%d of %d rows left out)\n", fast / decimation,
                  e.name.c_str(), 100 * (e.value / t - 1), res.left_out_rows, res.rows);
      EXPECT_NEAR(e.value, t, 0.02 * t) << e.name << " at " << fast / decimation << " Hz";
      if (e.name == "inertia_kg_m2") {
        EXPECT_TRUE(e.flags.empty()) << e.flags.front();
      }
    }
  }
  const IdentificationResult plain = identify(24000.0, 6, false);
  const double J = plain.model.parameter("inertia_kg_m2"),
               t = EmaModel().parameter("inertia_kg_m2");
  std::printf("plain least squares at 4 kHz: inertia %+.2f %%\n", 100 * (J / t - 1));
  EXPECT_GT(J, 1.03 * t);
}

TEST(Identification, ALongSteadyRecordingDoesNotDriftTheInertia) {
  // 30 s of steady sine-spring motion after the start (seed 1, the mechanics): plain least
  // squares let the inputs' noise into the inertia, +7.0 % (and +17.5 % over 60 s); with the
  // defaults' compensation it stays within 2 % (+0.6 %).
  const Recording r = simulate("sine-spring-high-nominal", 30.0, {}, true, 1);
  const EmaModel start;
  IdentificationOptions o = fitting_only(start, kMechanics);
  const double t = start.parameter("inertia_kg_m2");
  const IdentificationResult defaults = identify_parameters(start, {r}, o);
  ASSERT_TRUE(defaults.converged()) << defaults.summary.message;
  o.compensate_input_noise = false;
  o.outlier_sigma = 0.0;
  const IdentificationResult plain = identify_parameters(start, {r}, o);
  const double J = defaults.model.parameter("inertia_kg_m2"),
               J_plain = plain.model.parameter("inertia_kg_m2");
  std::printf("inertia over 30 s: defaults %+.2f %%, plain least squares %+.2f %%\n",
              100 * (J / t - 1), 100 * (J_plain / t - 1));
  EXPECT_NEAR(J, t, 0.02 * t);
  EXPECT_GT(J_plain, 1.05 * t);
}

TEST(Identification, WarnsWhereTheInputsJumpWithinASample) {
  // A constant load flips with a triangle's speed at every reversal (1 s apart), faster than the
  // samples; a spring load on a sine does not, and the start from rest is one step only.
  const auto warned = [](const std::string& scenario) {
    IdentificationOptions o;
    o.solver.max_iterations = 1;  // the warning comes from the data, before the solver
    const IdentificationResult r =
        identify_parameters(EmaModel(), {simulate(scenario, 4.0, {}, false)}, o);
    return std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
      return w.find("jumps within one sample") != std::string::npos;
    });
  };
  EXPECT_TRUE(warned("triangle-constant-high-nominal"));
  EXPECT_FALSE(warned("sine-spring-high-nominal"));
  EXPECT_FALSE(warned("sine-constant-high-nominal"));
}

TEST(NoiseSigma, WhiteNoiseAndTheQuantizationFloor) {
  Rng rng(3);
  std::vector<double> white(20000), quantized(20000);
  for (std::size_t k = 0; k < white.size(); ++k) {
    white[k] = 0.1 * rng.normal() + std::sin(1e-3 * static_cast<double>(k));
    // a slow ramp logged in steps of 0.5: most samples equal the last, median |d2| = 0
    quantized[k] = 0.5 * std::round((1e-4 * static_cast<double>(k) + 0.01 * rng.normal()) / 0.5);
  }
  EXPECT_NEAR(noise_sigma(white), 0.1, 0.005);  // the robust estimate, untouched by the floor
  EXPECT_DOUBLE_EQ(noise_sigma(quantized), 0.5 / std::sqrt(12.0));
  EXPECT_EQ(noise_sigma(std::vector<double>(100, 300.0)), 1e-12);  // never changes: the floor
}

TEST(NoiseSigma, AMotionSampledSlowlyIsNotTakenForNoise) {
  // White noise of 0.01 on a sine whose curvature per sample, A (omega h)^2 = 1 * 0.3^2 = 0.09,
  // dominates the second differences: they estimate about 0.09 / sqrt(6) * 0.6745 * 1.48 ~ 0.03,
  // three times the noise; the third differences, where the motion shrinks by omega h = 0.3,
  // give the noise within 40 %.
  Rng rng(4);
  std::vector<double> slow(20000), white(20000);
  for (std::size_t k = 0; k < slow.size(); ++k) {
    slow[k] = std::sin(0.3 * static_cast<double>(k)) + 0.01 * rng.normal();
    white[k] = 0.1 * rng.normal() + std::sin(1e-3 * static_cast<double>(k));
  }
  const NoiseEstimate s = sensor_noise(slow);
  EXPECT_TRUE(s.motion_dominated);
  EXPECT_GT(s.from_second, 2.0 * s.from_third);
  EXPECT_DOUBLE_EQ(s.sigma, s.from_third);
  EXPECT_NEAR(s.sigma, 0.01, 0.004);
  const NoiseEstimate w = sensor_noise(white);
  EXPECT_FALSE(w.motion_dominated);
  EXPECT_NEAR(w.from_third / w.from_second, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(w.sigma, noise_sigma(white));
}

TEST(Identification, AQuantizedThermometerDoesNotOutweighTheMechanics) {
  // Both temperatures logged in whole degF (0.556 K steps), as a slow data logger writes them:
  // their second differences are mostly 0, and a noise estimate from them alone (1e-12 K) gave
  // the thermal rows 10^22 times their weight; the inertia came out 11 % off, "not determined".
  Recording r = simulate("sine-spring-high-nominal", 12.0);
  const double q = 5.0 / 9.0;
  for (const char* c : {"temp_motor", "temp_nut"})
    for (double& t : r.groups[0].channel(c).samples) t = q * std::round(t / q);
  IdentificationOptions o = fitting_only(EmaModel(), kMechanics);
  o.fixed.push_back("screw_lead_m");
  const IdentificationResult fit = identify_parameters(EmaModel(), {r}, o);
  EXPECT_TRUE(fit.summary.converged()) << fit.summary.message;
  EXPECT_NEAR(fit.model.parameter("inertia_kg_m2"), 2e-4, 0.02 * 2e-4);
  EXPECT_NEAR(fit.model.parameter("efficiency"), 0.9, 0.002);
}

TEST(Identification, AStuckSensorIsAnErrorNamingIt) {
  // A thermocouple reading 300 K throughout has no estimable noise (sigma 1e-12): its rows would
  // outweigh the rest by 10^20; identification names it instead of fitting to it.
  Recording r = simulate("sine-spring-high-nominal", 2.0);
  for (double& t : r.groups[0].channel("temp_nut").samples) t = 300.0;
  const std::string message = testing::error_of([&] { identify_parameters(EmaModel(), {r}); });
  EXPECT_NE(message.find("recording 1: temp_nut reads 300 at every sample"), std::string::npos)
      << message;
}

TEST(Identification, MissingChannelIsNamed) {
  Recording r = simulate("sine-spring-high-nominal", 1.0);
  RateGroup g(r.groups[0].sample_rate_hz(), 0.0);
  for (const Channel& c : r.groups[0].channels())
    if (c.name != "load") g.add(c);
  r.groups[0] = g;
  const std::string message = testing::error_of([&] { identify_parameters(EmaModel(), {r}); });
  EXPECT_NE(message.find("'load'"), std::string::npos) << message;
}

// The 2 s recording with one sample of `channel` set to `value`: identify (whose solver's start
// fails) and a fit of it must both end in an error that mentions every one of `expected`.
void expect_corrupt_sample_named(const std::string& channel, double value,
                                 const std::vector<std::string>& expected) {
  Recording r = simulate("sine-spring-high-nominal", 2.0);
  r.groups[0].channel(channel).samples[1500] = value;
  for (const auto& run : std::vector<std::function<void()>>{
           [&] { identify_parameters(EmaModel(), {r}); },
           [&] { evaluate_model_fit(EmaModel(), {r}, {}, IdentificationOptions{}); }}) {
    const std::string message = testing::error_of(run);
    for (const std::string& e : expected)
      EXPECT_NE(message.find(e), std::string::npos) << channel << ": " << message;
  }
}

TEST(Identification, ACorruptInputIsAnErrorNamingWhereItIs) {
  // One current sample with a stray exponent overflows the torque balance: the error says where
  // the inputs are largest.
  expect_corrupt_sample_named("current", 1e308, {"not finite", "|current [A]| 1e+308 at 0.5000 s"});
  // A measured position of 1e213 m leaves the model finite, but its residual's square overflows
  // the cost: the error names the channel and the time instead of printing a fit of -inf %.
  expect_corrupt_sample_named("position", -1e213,
                              {"recording 1, position near 0.50", "a corrupt value?"});
}

}  // namespace
}  // namespace emadiag

namespace emadiag {
namespace {

// A fit of the base model whose free parameters are K_t, J and the viscous damping, the flags
// made by hand: each rule of estimation/fit_usability.h on a case that triggers it.
IdentificationResult hand_made_fit(double kt, double kt_se, double rho) {
  IdentificationResult r;
  r.summary.status = SolverStatus::converged;
  r.model = EmaModel();
  const ParameterSet& ps = r.model.parameters();
  r.free_names = {"torque_constant_Nm_A", "inertia_kg_m2"};
  for (const Parameter& p : ps.all()) {
    const bool free = p.name == r.free_names[0] || p.name == r.free_names[1];
    r.parameters.push_back(
        {p.name, p.unit, p.value, free ? 0.01 * std::abs(p.value) : 0.0, p.value, !free, {}});
    if (p.name == r.free_names[0]) r.parameters.back().value = kt;
    if (p.name == r.free_names[0]) r.parameters.back().standard_error = kt_se;
  }
  r.summary.correlation = Eigen::Matrix2d{{1.0, rho}, {rho, 1.0}};
  return r;
}

TEST(FitUsability, ADeterminedFitIsUsable) {
  const FitUsability u = assess_fit_usability(hand_made_fit(0.5, 0.005, 0.3));
  EXPECT_TRUE(u.usable);
  EXPECT_TRUE(u.undetermined.empty());
  EXPECT_TRUE(u.cautions.empty());
}

TEST(FitUsability, EachDegeneracyMakesItUnusableAndSaysWhy) {
  const double kt_min = EmaModel().parameters().find("torque_constant_Nm_A")->min;
  const std::vector<std::string> kt_only{"torque_constant_Nm_A"},
      both{"inertia_kg_m2", "torque_constant_Nm_A"};
  struct Case {
    IdentificationResult fit;
    std::string words;
    std::vector<std::string> undetermined;
  };
  const std::vector<Case> cases{
      {hand_made_fit(kt_min, 0.001, 0.3), "sits at its bound", kt_only},
      {hand_made_fit(0.5, 0.6, 0.3), "120 % of its value", kt_only},
      {hand_made_fit(0.5, 0.0, 0.3), "standard error of 0", kt_only},
      {hand_made_fit(0.5, 0.005, -0.995), "correlated (rho = -0.9950)", both},
  };
  for (const Case& c : cases) {
    const FitUsability u = assess_fit_usability(c.fit);
    EXPECT_FALSE(u.usable) << c.words;
    ASSERT_EQ(u.cautions.size(), 1u) << c.words;
    EXPECT_NE(u.cautions.front().find(c.words), std::string::npos) << u.cautions.front();
    EXPECT_NE(u.cautions.front().find("torque_constant_Nm_A"), std::string::npos);
    EXPECT_EQ(u.undetermined, c.undetermined) << c.words;
  }
  IdentificationResult unconverged = hand_made_fit(0.5, 0.005, 0.3);
  unconverged.summary.status = SolverStatus::iteration_limit;
  unconverged.summary.message = "Maximum_Iterations_Exceeded";
  const FitUsability u = assess_fit_usability(unconverged);
  EXPECT_FALSE(u.usable);
  EXPECT_NE(u.cautions.front().find("did not converge (Maximum_Iterations_Exceeded)"),
            std::string::npos);
}

}  // namespace
}  // namespace emadiag
