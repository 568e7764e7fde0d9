// The EKF on the nonlinear EMA model, on simulated data whose truth is known (the same run
// simulated without sensor noise: the noise streams do not touch the dynamics).
#include <gtest/gtest.h>

#include "datasets/scenarios.h"
#include "observers/ema_ekf.h"

namespace emadiag {
namespace {

Recording simulate(const std::string& name, double seconds, bool noise) {
  Scenario s = parse_scenario(name);
  s.duration_s = seconds;
  s.onset_s = seconds;
  TestStandConfig c = scenario_config(s, 9);
  if (!noise) c.noise = SensorNoise{0, 0, 0, 0, 0, 0, 0};
  return simulate_recording(c);
}

TEST(EmaEkf, ConvergesFromAWrongStartAndStaysConsistent) {
  const Recording noisy = simulate("sine-spring-low-nominal", 20.0, true);
  const Recording truth = simulate("sine-spring-low-nominal", 20.0, false);
  const EmaModel model;
  const auto& g = noisy.groups[0];
  const auto& y_pos = g.channel("position").samples;
  const auto& y_vel = g.channel("velocity").samples;
  const auto& y_tw = g.channel("temp_motor").samples;
  const auto& y_tn = g.channel("temp_nut").samples;
  const auto& i = g.channel("current").samples;
  const auto& f = g.channel("load").samples;
  const double rpr = model.rod_per_radian();
  // Start 2 K off in both temperatures and 5 rad/s off in speed.
  Eigen::Vector4d x0(y_pos[0] / rpr, y_vel[0] + 5.0, y_tw[0] + 2.0, y_tn[0] - 2.0);
  const Eigen::Matrix4d P0 = Eigen::Vector4d(1e-4, 25.0, 4.0, 4.0).asDiagonal();
  EmaExtendedKalmanFilter ekf(model, x0, P0);
  const double h = 1.0 / g.sample_rate_hz();
  double nis = 0.0, worst_speed = 0.0, worst_tn = 0.0;
  int n = 0;
  for (std::size_t k = 1; k < g.size(); ++k) {
    ekf.step(h, i[k - 1], f[k - 1], Eigen::Vector4d(y_pos[k], y_vel[k], y_tw[k], y_tn[k]));
    if (g.time(k) < 10.0) continue;  // after convergence
    nis += ekf.filter().nis();
    ++n;
    worst_speed =
        std::max(worst_speed, std::abs(ekf.filter().x()[1] - truth.channel("velocity").samples[k]));
    worst_tn =
        std::max(worst_tn, std::abs(ekf.filter().x()[3] - truth.channel("temp_nut").samples[k]));
  }
  std::printf(
      "EKF after 10 s: mean NIS %.3f (4 expected), max |speed error| %.4f rad/s, max |T_n error| "
      "%.4f K\n",
      nis / n, worst_speed, worst_tn);
  EXPECT_LT(worst_tn, 0.1);     // from 2 K off, the thermocouple's sigma is 0.1 K
  EXPECT_LT(worst_speed, 0.3);  // the resolver's sigma is 0.05 rad/s: 6 sigma over 30000 samples
  // Consistency: the mean NIS of 30000 samples of a chi-square(4) has sd 0.016 if independent; the
  // band allows for the inputs held over a step (the model is then very slightly imperfect).
  EXPECT_GT(nis / n, 3.8);
  EXPECT_LT(nis / n, 4.2);
}

}  // namespace
}  // namespace emadiag
