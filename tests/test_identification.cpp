// Identification of the EMA model: exact derivatives, recovery of known parameters from simulated
// data, and flags when the data cannot tell.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "datasets/scenarios.h"
#include "estimation/ema_identification.h"
#include "estimation/fit_usability.h"
#include "estimation/model_fit.h"
#include "identification_stands.h"
#include "lib/io/recording_csv.h"
#include "lib/numerics/noise_sigma.h"
#include "lib/random.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

using namespace testing;  // the stands (identification_stands.h) and TempDir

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

}  // namespace
}  // namespace emadiag
