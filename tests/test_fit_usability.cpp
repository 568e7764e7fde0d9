// Whether an identification's result is usable: each rule of estimation/fit_usability.h on a fit
// made by hand to trigger it.
#include <gtest/gtest.h>

#include <string>

#include "estimation/ema_identification.h"
#include "estimation/fit_usability.h"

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
