// The per-window efficiency and friction: exact recovery on a synthetic torque balance.
#include <gtest/gtest.h>

#include <cmath>

#include "estimation/windowed_parameters.h"
#include "lib/error.h"

namespace emadiag {
namespace {

std::vector<WindowedParameters> run(double ridge, double eta_d, double eta_b, double b, double tc) {
  const EmaModel model;  // K_t, J, lead and the prior from the defaults
  const double Kt = model.parameter("torque_constant_Nm_A"), J = model.parameter("inertia_kg_m2");
  const double lead = model.parameter("screw_lead_m");
  WindowedParameterOptions o;
  o.ridge = ridge;
  WindowedParameterEstimator est(model, o);
  const double rate = 3000.0;
  est.begin(Metadata(), {{"3k", rate, {"current", "velocity", "load"}, {"A", "rad/s", "N"}}});
  const std::size_t n = static_cast<std::size_t>(6 * rate);
  std::vector<double> i(n), w(n), F(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate, a = 2 * M_PI * 0.5;
    w[k] = 60.0 * std::sin(a * t);
    const double wd = 60.0 * a * std::cos(a * t);
    F[k] = 3000.0 * std::sin(a * t + 0.7);  // motoring and back-driven in every window
    const double ts = lead / (2 * M_PI) * F[k];
    const double screw = ts * w[k] >= 0 ? ts / eta_d : ts * eta_b;
    i[k] = (screw + b * w[k] + tc * std::tanh(w[k]) + J * wd) / Kt;
  }
  for (std::size_t first = 0; first < n; first += 1111) {  // uneven chunks
    const std::size_t m = std::min<std::size_t>(1111, n - first);
    est.write(0, {std::span<const double>(i.data() + first, m),
                  std::span<const double>(w.data() + first, m),
                  std::span<const double>(F.data() + first, m)});
  }
  est.end();
  return est.windows();
}

TEST(WindowedParameters, RecoversEfficiencyAndFrictionPerWindow) {
  const auto windows = run(1e-12, 0.8, 0.7, 0.003, 0.05);
  ASSERT_EQ(windows.size(), 11u);
  for (const auto& p : windows) {
    // the only error is omega' by central difference, O(h^2)
    EXPECT_NEAR(p.efficiency_drive, 0.8, 2e-5);
    EXPECT_NEAR(p.efficiency_back, 0.7, 2e-5);
    EXPECT_NEAR(p.viscous_friction, 0.003, 1e-6);
    EXPECT_NEAR(p.coulomb_friction, 0.05, 2e-5);
  }
  EXPECT_DOUBLE_EQ(windows.front().end_s, 1.0);
  // the default prior (ridge 1e-3) pulls toward the model's values: little where the data decide
  // (efficiency), more for tau_c, which a sine speed makes nearly collinear with b omega (3.3 %)
  const auto shrunk = run(1e-3, 0.8, 0.7, 0.003, 0.05);
  EXPECT_NEAR(shrunk[3].efficiency_drive, 0.8, 0.8 * 3e-3);
  EXPECT_NEAR(shrunk[3].coulomb_friction, 0.05, 0.05 * 0.05);
}

TEST(WindowedParameters, NamesTheChannelsItNeeds) {
  WindowedParameterEstimator est{EmaModel()};
  EXPECT_THROW(est.begin(Metadata(), {{"3k", 3000.0, {"current", "load"}, {"A", "N"}}}),
               InputError);
}

}  // namespace
}  // namespace emadiag
