#include "observers/ema_residuals.h"

#include <algorithm>
#include <cmath>

#include "lib/error.h"
#include "observers/redundant_sensors.h"

namespace emadiag {

double HopSums::value(WindowStatistic s) const {
  if (n == 0) return NAN;
  switch (s) {
    case WindowStatistic::kMean:
      return sum / n;
    case WindowStatistic::kDirect:
      return direct;
    case WindowStatistic::kBias:
    case WindowStatistic::kGain: {
      const double det = n * s_phi2 - s_phi * s_phi;
      if (!(det > 1e-12 * n * s_phi2)) return s == WindowStatistic::kBias ? sum / n : NAN;
      const double g = (n * s_rphi - s_phi * sum) / det;
      return s == WindowStatistic::kGain ? g : (sum - g * s_phi) / n;
    }
  }
  return NAN;
}

namespace {

class KinematicParity : public ResidualGenerator {
 public:
  explicit KinematicParity(double rod_per_radian) : rpr_(rod_per_radian) {}
  std::vector<std::string> names() const override { return {"kinematic"}; }
  std::vector<WindowStatistic> statistics() const override { return {WindowStatistic::kMean}; }
  std::vector<std::string> required_channels() const override { return {"position", "velocity"}; }
  std::vector<double> resolution() const override { return {2e-8}; }  // m per sample
  std::string description() const override {
    return "LVDT position change vs integrated resolver speed (parity space, order 1)";
  }
  ResidualNeeds needs() const override { return {0, "", "motion (any speed)", true}; }
  void consume(const Hop& hop, std::span<HopSums> sums) override {
    const auto x = hop.slow_channel("position"), w = hop.slow_channel("velocity");
    const double h = 1.0 / hop.slow_rate_hz;
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (have_) sums[0].add(x[k] - x_ - rpr_ * h * 0.5 * (w[k] + w_));
      x_ = x[k];
      w_ = w[k];
      have_ = true;
    }
  }

 private:
  double rpr_, x_ = 0, w_ = 0;
  bool have_ = false;
};

class Tracking : public ResidualGenerator {
 public:
  std::vector<std::string> names() const override { return {"tracking"}; }
  std::vector<WindowStatistic> statistics() const override { return {WindowStatistic::kMean}; }
  std::vector<std::string> required_channels() const override {
    return {"position_cmd", "position"};
  }
  std::vector<double> resolution() const override { return {5e-6}; }  // m
  std::string description() const override { return "commanded vs measured rod position"; }
  ResidualNeeds needs() const override { return {0, "", "a commanded motion", false}; }
  void consume(const Hop& hop, std::span<HopSums> sums) override {
    const auto c = hop.slow_channel("position_cmd"), x = hop.slow_channel("position");
    for (std::size_t k = 0; k < x.size(); ++k) sums[0].add(c[k] - x[k]);
  }
};

class CurrentConsistency : public ResidualGenerator {
 public:
  std::vector<std::string> names() const override { return {"current"}; }
  std::vector<WindowStatistic> statistics() const override { return {WindowStatistic::kMean}; }
  std::vector<std::string> required_channels() const override {
    return {"current", "phase_a", "phase_b", "phase_c"};
  }
  std::vector<double> resolution() const override { return {0.01}; }  // A
  std::string description() const override {
    return "drive's torque-producing current vs the phase currents' magnitude";
  }
  ResidualNeeds needs() const override {
    // sqrt(2/3 (a^2 + b^2 + c^2)) is the magnitude at each instant for balanced phases: no rate
    return {0, "", "current (any motion or load)", false};
  }
  void consume(const Hop& hop, std::span<HopSums> sums) override {
    const auto i = hop.slow_channel("current");
    const auto a = hop.fast_channel("phase_a"), b = hop.fast_channel("phase_b"),
               c = hop.fast_channel("phase_c");
    const std::size_t per = a.size() / std::max<std::size_t>(1, i.size());
    for (std::size_t k = 0; k < i.size(); ++k) {
      double m = 0.0;
      for (std::size_t j = k * per; j < (k + 1) * per; ++j)
        m += std::sqrt((2.0 / 3.0) * (a[j] * a[j] + b[j] * b[j] + c[j] * c[j]));
      m /= static_cast<double>(per);
      sums[0].add(i[k] - (i[k] >= 0.0 ? m : -m));
    }
  }
};

class TorqueBalance : public ResidualGenerator {
 public:
  explicit TorqueBalance(const EmaModel& model) : model_(model), p_(model.parameters().values()) {}
  std::vector<std::string> names() const override { return {"torque_bias", "torque_gain"}; }
  std::vector<WindowStatistic> statistics() const override {
    return {WindowStatistic::kBias, WindowStatistic::kGain};
  }
  std::vector<std::string> required_channels() const override {
    return {"current", "load", "velocity"};
  }
  std::vector<double> resolution() const override { return {0.01, 0.005}; }  // N m, -
  std::string description() const override {
    return "motor torque K_t i vs screw torque at the measured load, friction and J omega'";
  }
  ResidualNeeds needs() const override {
    return {1000.0,
            "omega' is a central difference over two samples and the current one sample: both "
            "must hold nearly still within a sample, which a servo drive's millisecond current "
            "and speed transients allow at 1 kHz and faster",
            "motion under load (torque_gain: a screw torque away from zero)", false};
  }
  void consume(const Hop& hop, std::span<HopSums> sums) override {
    const auto i = hop.slow_channel("current"), f = hop.slow_channel("load"),
               w = hop.slow_channel("velocity");
    const double h = 1.0 / hop.slow_rate_hz;
    for (std::size_t k = 0; k < w.size(); ++k) {
      history_[0] = history_[1];
      history_[1] = history_[2];
      history_[2] = {w[k], i[k], f[k]};
      if (++count_ < 3) continue;
      // The residual of the middle sample, with omega' by central difference.
      const Sample& m = history_[1];
      const double omega_dot = (history_[2].omega - history_[0].omega) / (2.0 * h);
      const double ta = p_[kAmbientTemperature];
      const auto r = model_.rates<double>(p_, EmaState<double>{0.0, m.omega, ta, ta},
                                          EmaInputs<double>{0.0, m.force});
      const double residual = p_[kTorqueConstant] * m.current - r.screw_torque - r.friction_torque -
                              p_[kInertia] * omega_dot;
      sums[0].add(residual, r.screw_torque);
      sums[1].add(residual, r.screw_torque);
    }
  }

 private:
  struct Sample {
    double omega = 0, current = 0, force = 0;
  };
  const EmaModel& model_;
  std::vector<double> p_;
  std::array<Sample, 3> history_{};
  long count_ = 0;
};

// A thermal node observer: the model's temperature rate from the measured inputs, corrected with
// the node's sensor by the fixed gain K = h / tau_obs (the steady-state Kalman gain of a
// random-walk model error with Q / R = K^2 / (1 - K)). Starts at the first reading.
class ThermalObserver : public ResidualGenerator {
 public:
  enum class Node { kWinding, kNut };
  ThermalObserver(const EmaModel& model, Node node, double tau_obs)
      : model_(model), p_(model.parameters().values()), node_(node), tau_(tau_obs) {}
  std::vector<std::string> names() const override {
    return {node_ == Node::kWinding ? "thermal_motor" : "thermal_nut"};
  }
  std::vector<WindowStatistic> statistics() const override { return {WindowStatistic::kMean}; }
  std::vector<std::string> required_channels() const override {
    if (node_ == Node::kWinding) return {"current", "temp_motor"};
    return {"load", "velocity", "temp_nut"};
  }
  std::vector<double> resolution() const override { return {0.02}; }  // K
  std::string description() const override {
    return node_ == Node::kWinding
               ? "stator RTD vs winding temperature predicted from i^2 R"
               : "nut thermocouple vs nut temperature predicted from the screw loss";
  }
  ResidualNeeds needs() const override {
    return {1.0,
            "the observer steps its temperature once a sample (Euler), which must be short "
            "against its gain's time constant",
            node_ == Node::kWinding ? "current (the winding's heat i^2 R)"
                                    : "motion under load (the screw's loss heats the nut)",
            false};
  }
  void consume(const Hop& hop, std::span<HopSums> sums) override {
    const bool winding = node_ == Node::kWinding;
    const auto y = hop.slow_channel(winding ? "temp_motor" : "temp_nut");
    const std::size_t n = y.size();
    // Inputs a node needs; the other node's temperature from its sensor when there is one.
    auto optional = [&](const char* name) {
      return hop.slow.count(name) ? hop.slow.at(name) : std::span<const double>();
    };
    const auto i = optional("current"), f = optional("load"), w = optional("velocity");
    const auto other = optional(winding ? "temp_nut" : "temp_motor");
    const double h = 1.0 / hop.slow_rate_hz, gain = h / tau_;
    if (!started_ && n > 0) {
      // Start at the first hop's mean reading: one noisy sample would be a transient to decay.
      estimate_ = 0.0;
      for (double v : y) estimate_ += v / static_cast<double>(n);
      started_ = true;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double ta = p_[kAmbientTemperature];
      const double tw = winding ? estimate_ : (other.empty() ? ta : other[k]);
      const double tn = winding ? (other.empty() ? ta : other[k]) : estimate_;
      const auto r =
          model_.rates<double>(p_, EmaState<double>{0.0, w.empty() ? 0.0 : w[k], tw, tn},
                               EmaInputs<double>{i.empty() ? 0.0 : i[k], f.empty() ? 0.0 : f[k]});
      estimate_ += h * (winding ? r.derivative.winding_temperature : r.derivative.nut_temperature);
      const double innovation = y[k] - estimate_;
      estimate_ += gain * innovation;
      sums[0].add(innovation);
    }
  }

 private:
  const EmaModel& model_;
  std::vector<double> p_;
  Node node_;
  double tau_, estimate_ = 0.0;
  bool started_ = false;
};

// The accelerometers as redundant sensors of the structure's vibration level: per window, each
// axis's log RMS minus its baseline (the mean over the first half of the calibration segment),
// compared by the generalized observer scheme; and the common level.
class AccelerometerBank : public ResidualGenerator {
 public:
  explicit AccelerometerBank(double baseline_s) : baseline_s_(baseline_s) {}
  std::vector<std::string> names() const override {
    return {"accel_x", "accel_y", "accel_z", "accel_nut", "accel_common"};
  }
  std::vector<WindowStatistic> statistics() const override {
    return std::vector<WindowStatistic>(5, WindowStatistic::kDirect);
  }
  std::vector<std::string> required_channels() const override {
    return {"accel_x", "accel_y", "accel_z", "accel_nut"};
  }
  std::vector<double> resolution() const override { return std::vector<double>(5, 0.02); }
  bool learns_baseline_from_the_recording() const override { return true; }
  std::string description() const override {
    return "each accelerometer's vibration level vs the median of the others (GOS); the common "
           "level";
  }
  ResidualNeeds needs() const override {
    return {10000.0,
            "the structure's modes (1.8 and 4.1 kHz on the test stand) must lie below the Nyquist "
            "frequency for their vibration level to be measured",
            "motion (the balls' rolling and a spall's impacts excite the structure)", false};
  }
  void consume(const Hop& hop, std::span<HopSums> sums) override {
    static const char* kAxes[] = {"accel_x", "accel_y", "accel_z", "accel_nut"};
    std::array<double, 4> energy{};
    std::size_t n = 0;
    for (int a = 0; a < 4; ++a) {
      const auto v = hop.fast_channel(kAxes[a]);
      double s = 0.0;
      for (double x : v) s += x * x;
      energy[a] = s;
      n = v.size();
    }
    std::vector<double> dev(4);
    const bool learn =
        hop.start_time_s + n / hop.fast_rate_hz <= baseline_s_ + 1e-9 || calibration_windows_ == 0;
    if (learn) ++calibration_windows_;
    for (int a = 0; a < 4; ++a) {
      // The window is this hop and the previous one.
      const double prev = windows_ == 0 ? energy[a] : previous_[a];
      const double level = 0.5 * std::log(std::max((energy[a] + prev) / (2.0 * n), 1e-24));
      previous_[a] = energy[a];
      if (learn) baseline_sum_[a] += level;
      dev[a] = level - baseline_sum_[a] / calibration_windows_;
    }
    ++windows_;
    const std::vector<double> r = generalized_residuals(dev);
    for (int a = 0; a < 4; ++a) sums[a].direct = r[static_cast<std::size_t>(a)];
    sums[4].direct = median(dev);
    for (auto& s : sums) s.add(s.direct);
  }

 private:
  double baseline_s_;
  std::array<double, 4> previous_{}, baseline_sum_{};
  int calibration_windows_ = 0, windows_ = 0;
};

}  // namespace

std::vector<std::unique_ptr<ResidualGenerator>> make_ema_residual_generators(
    const EmaModel& model, const EmaResidualOptions& options) {
  std::vector<std::unique_ptr<ResidualGenerator>> g;
  g.push_back(std::make_unique<KinematicParity>(model.rod_per_radian()));
  g.push_back(std::make_unique<Tracking>());
  g.push_back(std::make_unique<CurrentConsistency>());
  g.push_back(std::make_unique<TorqueBalance>(model));
  g.push_back(std::make_unique<ThermalObserver>(model, ThermalObserver::Node::kWinding,
                                                options.thermal_observer_time_constant_s));
  g.push_back(std::make_unique<ThermalObserver>(model, ThermalObserver::Node::kNut,
                                                options.thermal_observer_time_constant_s));
  // Baselines from the first half of the calibration; the bank calibrates on the second half.
  g.push_back(std::make_unique<AccelerometerBank>(0.5 * options.calibration_s));
  return g;
}

}  // namespace emadiag
