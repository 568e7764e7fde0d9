// The physics of the model and the simulator, against analytic results and conservation.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>

#include "datasets/scenarios.h"
#include "datasets/test_stand.h"
#include "lib/model/ema_model.h"
#include "lib/numerics/runge_kutta.h"

namespace emadiag {
namespace {

// Blocked rotor, constant current: integrate the two thermal states only.
Eigen::Vector2d thermal_run(const EmaModel& m, double current, double seconds, double h) {
  const std::vector<double> p = m.parameters().values();
  const double ta = p[kAmbientTemperature];
  Eigen::Vector2d T(ta, ta);
  auto f = [&](double, const Eigen::Vector2d& x) {
    const auto r =
        m.rates<double>(p, EmaState<double>{0.0, 0.0, x[0], x[1]}, EmaInputs<double>{current, 0.0});
    return Eigen::Vector2d(r.derivative.winding_temperature, r.derivative.nut_temperature);
  };
  for (double t = 0.0; t < seconds - 1e-9; t += h) T = rk4_step(f, t, T, h);
  return T;
}

TEST(Physics, ConstantCurrentWindingSettlesAtAmbientPlusPowerTimesResistance) {
  const EmaModel m;
  const double i = 10.0, R = m.parameter("winding_resistance_ohm");
  const double Rw = m.parameter("winding_thermal_resistance_K_W"),
               Cw = m.parameter("winding_heat_capacity_J_K");
  const double ta = m.parameter("ambient_temperature_K"), P = i * i * R;
  const Eigen::Vector2d steady = thermal_run(m, i, 30.0 * Rw * Cw, 0.5);
  EXPECT_NEAR(steady[0], ta + P * Rw, 0.005 * P * Rw);  // the 0.5 %
  EXPECT_NEAR(steady[0], ta + P * Rw, 1e-6);            // what RK4 actually reaches
  EXPECT_NEAR(steady[1], ta, 1e-12);                    // no path to the nut in the base model
  // And the first-order transient T_amb + P R_w (1 - exp(-t / (R_w C_w))) along the way.
  const double tau = Rw * Cw;
  EXPECT_NEAR(thermal_run(m, i, tau, 0.5)[0], ta + P * Rw * (1.0 - std::exp(-1.0)), 1e-6 * P * Rw);
}

TEST(Physics, TemperatureDependentResistanceSettlesWhereTheFixedPointSays) {
  const EmaModel m({"winding_resistance_temperature"});
  const double i = 10.0, R0 = m.parameter("winding_resistance_ohm");
  const double Rw = m.parameter("winding_thermal_resistance_K_W"),
               Cw = m.parameter("winding_heat_capacity_J_K");
  const double alpha = m.parameter("winding_temperature_coefficient_1_K");
  // dT = i^2 R0 (1 + alpha dT) R_w  =>  dT = i^2 R0 R_w / (1 - alpha i^2 R0 R_w)
  const double expected = i * i * R0 * Rw / (1.0 - alpha * i * i * R0 * Rw);
  const Eigen::Vector2d steady = thermal_run(m, i, 40.0 * Rw * Cw, 0.5);
  EXPECT_NEAR(steady[0] - m.parameter("ambient_temperature_K"), expected, 1e-5 * expected);
}

// A sink that keeps nothing: the energy ledger is all these tests need.
class NullSink : public RecordingSink {
 public:
  void begin(const Metadata&, const std::vector<RateGroupLayout>&) override {}
  void write(std::size_t, const std::vector<std::span<const double>>&) override {}
  void end() override {}
};

void expect_power_balance(const std::string& scenario, const std::vector<std::string>& effects) {
  Scenario s = parse_scenario(scenario);
  s.duration_s = 2.0;  // one command period
  s.onset_s = 1.0;     // a component fault switches on mid-cycle
  TestStandConfig c = scenario_config(s, 11, effects);
  NullSink sink;
  const EnergyLedger e = simulate_test_stand(c, sink).energy;
  const double out = e.mechanical + e.copper_loss + e.nut_heat + e.kinetic_change + e.conservative;
  std::printf("%s: electrical %.6f J, out %.6f J, relative imbalance %.2e\n", scenario.c_str(),
              e.electrical, out, (e.electrical - out) / e.electrical);
  EXPECT_GT(e.electrical, 10.0) << scenario;
  EXPECT_NEAR(e.electrical, out, 0.01 * e.electrical) << scenario;  // the 1 %
  EXPECT_NEAR(e.electrical, out, 1e-6 * e.electrical) << scenario;  // what the bookkeeping gives
  EXPECT_GT(e.copper_loss, 0.0);
  EXPECT_GT(e.nut_heat, 0.0);
  // Heat: what went into each node is stored or went to ambient.
  EXPECT_NEAR(e.copper_loss, e.winding_heat_stored + e.winding_to_ambient, 1e-6 * e.copper_loss);
  EXPECT_NEAR(e.nut_heat, e.nut_heat_stored + e.nut_to_ambient, 1e-6 * e.nut_heat);
}

TEST(Physics, PowerBalanceOverACycleDrivingLoad) {
  expect_power_balance("sine-constant-high-nominal", {"coulomb_friction", "cogging_torque"});
}

TEST(Physics, PowerBalanceOverACycleWithBackDrivingSpring) {
  expect_power_balance("sine-spring-high-ball_jam", {"coulomb_friction", "efficiency_asymmetry"});
}

struct JamRun {
  double rms_current, nut_slope;
};

// Least-squares slope of y(t_k) over the samples.
double fitted_slope(const std::vector<double>& t, const std::vector<double>& y) {
  double mt = 0, my = 0;
  for (std::size_t k = 0; k < t.size(); ++k) mt += t[k], my += y[k];
  mt /= t.size();
  my /= t.size();
  double num = 0, den = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    num += (t[k] - mt) * (y[k] - my), den += (t[k] - mt) * (t[k] - mt);
  return num / den;
}

JamRun run_constant_high(const std::string& fault, double seconds) {
  Scenario s = parse_scenario("sine-constant-high-" + fault);
  s.duration_s = seconds;
  s.onset_s = 0.0;
  TestStandConfig c = scenario_config(s, 5);
  MemoryRecordingSink sink;
  simulate_test_stand(c, sink);
  const RateGroup& g = sink.recording().groups[0];
  double ss = 0.0;
  for (double i : g.channel("current").samples) ss += i * i;
  std::vector<double> t(g.size());
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = g.time(k);
  return {std::sqrt(ss / g.size()), fitted_slope(t, g.channel("temp_nut").samples)};
}

// The equations' prediction along the commanded motion: current needed and heat into the nut.
struct Prediction {
  double rms_current, mean_nut_heat;
};

Prediction predict(const EmaModel& m, double jam_factor) {
  std::vector<double> p = m.parameters().values();
  p[kEfficiency] *= jam_factor;
  const TestCondition cond = parse_scenario("sine-constant-high-nominal").condition;
  const MotionCommand motion;
  const ControllerGains gains;
  const double rpr = m.rod_per_radian(), w = 2.0 * M_PI * motion.frequency_hz;
  double ss = 0, heat = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double t = k / (n * motion.frequency_hz);
    const double v = motion.amplitude_m * w * std::cos(w * t),
                 a = -motion.amplitude_m * w * w * std::sin(w * t);
    const double force = cond.peak_load_N() * std::tanh(v / gains.constant_load_smoothing_m_s);
    const auto r = m.rates<double>(p, EmaState<double>{0.0, v / rpr, 300.0, 300.0},
                                   EmaInputs<double>{0.0, force});
    // J omega' = K_t i - (load and friction torques) = K_t i + J omega'_0
    const double i = p[kInertia] * (a / rpr - r.derivative.omega) / p[kTorqueConstant];
    ss += i * i;
    heat += r.power.screw_loss + r.power.friction_loss;
  }
  return {std::sqrt(ss / n), heat / n};
}

TEST(Physics, BallJamRaisesCurrentAndNutHeatingAsTheEquationsPredict) {
  const double seconds = 4.0;  // two command periods
  const JamRun nominal = run_constant_high("nominal", seconds);
  const JamRun jam = run_constant_high("ball_jam", seconds);
  const EmaModel m;
  const double factor = find_effect("ball_jam").parameters()[0].default_value;
  const Prediction pn = predict(m, 1.0), pj = predict(m, factor);

  std::printf("RMS current nominal %.4f A (predicted %.4f), jam %.4f A (predicted %.4f)\n",
              nominal.rms_current, pn.rms_current, jam.rms_current, pj.rms_current);
  EXPECT_NEAR(nominal.rms_current, pn.rms_current, 0.03 * pn.rms_current);
  EXPECT_NEAR(jam.rms_current, pj.rms_current, 0.03 * pj.rms_current);
  EXPECT_NEAR(jam.rms_current / nominal.rms_current, pj.rms_current / pn.rms_current, 0.02);
  EXPECT_GT(jam.rms_current / nominal.rms_current, 1.2);

  // The warm start balances the nominal heat, so the nominal nut temperature is flat and the jam's
  // extra heat dP drives T_n = dP R_n (1 - exp(-t / tau)); its least-squares slope over the run:
  const double Rn = m.parameter("nut_thermal_resistance_K_W"),
               Cn = m.parameter("nut_heat_capacity_J_K");
  const double dP = pj.mean_nut_heat - pn.mean_nut_heat, tau = Rn * Cn;
  std::vector<double> t, rise;
  for (int k = 0; k < 4000; ++k) {
    t.push_back(seconds * k / 4000.0);
    rise.push_back(dP * Rn * (1.0 - std::exp(-t.back() / tau)));
  }
  const double expected_slope = fitted_slope(t, rise);
  std::printf("nut slope nominal %.5f K/s, jam %.5f K/s, predicted jam - nominal %.5f K/s\n",
              nominal.nut_slope, jam.nut_slope, expected_slope);
  EXPECT_LT(std::abs(nominal.nut_slope), 0.05 * expected_slope);
  EXPECT_NEAR(jam.nut_slope - nominal.nut_slope, expected_slope, 0.03 * expected_slope);
}

TEST(Integrator, Rk4ErrorFallsSixteenfoldPerHalvingOnDecay) {
  auto f = [](double, const Eigen::Matrix<double, 1, 1>& x) {
    return Eigen::Matrix<double, 1, 1>(-x);
  };
  double previous = 0.0;
  for (int n : {10, 20, 40, 80}) {
    Eigen::Matrix<double, 1, 1> x(1.0);
    for (int k = 0; k < n; ++k) x = rk4_step(f, k * 1.0 / n, x, 1.0 / n);
    const double err = std::abs(x[0] - std::exp(-1.0));
    if (previous > 0.0) {
      EXPECT_NEAR(previous / err, 16.0, 1.0) << n;
    }
    previous = err;
  }
}

TEST(Integrator, SimulatorErrorFallsAtFourthOrderWhenTheStepIsHalved) {
  // A smooth closed loop (sine command, spring load, no saturation), noise off.
  auto velocity_at = [](double rate) {
    Scenario s = parse_scenario("sine-spring-low-nominal");
    s.duration_s = 0.02;
    TestStandConfig c = scenario_config(s, 1);
    c.fast_rate_hz = rate;
    c.slow_decimation = 1;
    c.warm_start = false;
    c.noise = SensorNoise{0, 0, 0, 0, 0, 0, 0};
    MemoryRecordingSink sink;
    simulate_test_stand(c, sink);
    return sink.recording()
        .groups[0]
        .channel("velocity")
        .samples[static_cast<std::size_t>(0.01 * rate)];
  };
  const double v1 = velocity_at(24000), v2 = velocity_at(48000), v3 = velocity_at(96000),
               v4 = velocity_at(192000);
  const double e1 = std::abs(v1 - v2), e2 = std::abs(v2 - v3), e3 = std::abs(v3 - v4);
  std::printf("step-halving error ratios %.2f, %.2f (fourth order: 16)\n", e1 / e2, e2 / e3);
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
  EXPECT_GT(e2 / e3, 13.0);
  EXPECT_LT(e2 / e3, 19.0);
}

}  // namespace
}  // namespace emadiag
