#include "datasets/test_stand.h"

#include "datasets/sensor_fault_sink.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "lib/error.h"
#include "lib/numerics/runge_kutta.h"
#include "lib/units.h"

namespace emadiag {

std::string TestCondition::name() const {
  return fmt::format("{}-{}-{}", profile == MotionProfile::kSine ? "sine" : "triangle",
                     load == LoadType::kConstant ? "constant" : "spring",
                     level == LoadLevel::kLow ? "low" : "high");
}

double TestCondition::peak_load_N() const {
  const double lbf = load == LoadType::kConstant ? (level == LoadLevel::kLow ? 900.0 : 1800.0)
                                                 : (level == LoadLevel::kLow ? 860.0 : 1725.0);
  return lbf * kNewtonPerPoundForce;
}

std::vector<RateGroupLayout> test_stand_layouts(const TestStandConfig& config) {
  const double slow = config.fast_rate_hz / config.slow_decimation;
  RateGroupLayout s{
      fmt::format("{}k", static_cast<int>(std::lround(slow / 1000.0))),
      slow,
      {"position_cmd", "position", "velocity", "current", "load", "temp_motor", "temp_nut"},
      {"m", "m", "rad_s", "A", "N", "K", "K"}};
  RateGroupLayout f{fmt::format("{}k", static_cast<int>(std::lround(config.fast_rate_hz / 1000.0))),
                    config.fast_rate_hz,
                    {"accel_x", "accel_y", "accel_z", "accel_nut", "phase_a", "phase_b", "phase_c"},
                    {"m_s2", "m_s2", "m_s2", "m_s2", "A", "A", "A"}};
  return {s, f};
}

StandRates stand_rates_for(double slow_rate_hz) {
  EMADIAG_CHECK(slow_rate_hz > 0 && slow_rate_hz <= kStandStepRateHz &&
                    slow_rate_hz == std::round(slow_rate_hz),
                "slow rate a whole number of Hz up to the stand's step");
  const int decimation = static_cast<int>(std::ceil(kStandStepRateHz / slow_rate_hz - 1e-12));
  return {decimation * slow_rate_hz, decimation};
}

std::vector<CsvChannelFormat> test_stand_csv_formats(bool paper_units) {
  auto unit = [&](const char* paper) -> std::optional<Unit> {
    if (!paper_units) return std::nullopt;
    return find_unit(paper);
  };
  const int accel_decimals = paper_units ? 5 : 4;
  return {{"position_cmd", unit("in"), 8},
          {"position", unit("in"), 8},
          {"velocity", std::nullopt, 4},
          {"current", std::nullopt, 4},
          {"load", unit("lbf"), 2},
          {"temp_motor", unit("F"), 4},
          {"temp_nut", unit("F"), 4},
          {"accel_x", unit("g"), accel_decimals},
          {"accel_y", unit("g"), accel_decimals},
          {"accel_z", unit("g"), accel_decimals},
          {"accel_nut", unit("g"), accel_decimals},
          {"phase_a", std::nullopt, 4},
          {"phase_b", std::nullopt, 4},
          {"phase_c", std::nullopt, 4}};
}

namespace {

// Closed-loop state: plant, current, PI integrator, and the energy accumulators.
enum Index {
  kTheta,
  kOmega,
  kTw,
  kTn,
  kCur,
  kZ,
  kEel,
  kEmech,
  kEcu,
  kEnut,
  kEcons,
  kEwamb,
  kEnamb,
  kDim
};
using StateVector = Eigen::Matrix<double, kDim, 1>;

struct Command {
  double x, v;
};

Command motion_command(const MotionCommand& m, MotionProfile profile, double t) {
  const double phase = 2.0 * M_PI * m.frequency_hz * t;
  if (profile == MotionProfile::kSine)
    return {m.amplitude_m * std::sin(phase),
            2.0 * M_PI * m.frequency_hz * m.amplitude_m * std::cos(phase)};
  // Exact triangle through 0 at t = 0, rising: ramps of slope 4 A f.
  const double c = std::cos(phase);
  return {m.amplitude_m * (2.0 / M_PI) * std::asin(std::sin(phase)),
          4.0 * m.amplitude_m * m.frequency_hz * (c > 0.0 ? 1.0 : (c < 0.0 ? -1.0 : 0.0))};
}

// What the loop computes besides the derivative, at the first RK stage (the sample instant).
struct Outputs {
  Command cmd;
  double force = 0.0, dissipated = 0.0;
};

class ClosedLoop {
 public:
  explicit ClosedLoop(const TestStandConfig& c)
      : c_(c), model_(c.truth), rpr_(c.truth.rod_per_radian()) {
    const double peak = c.condition.peak_load_N();
    spring_rate_ = peak / c.motion.amplitude_m;
    peak_ = peak;
  }

  double rod_per_radian() const { return rpr_; }

  double load_force(double t, double x_rod, double v_rod) const {
    const double level = c_.load_step && t >= c_.load_step->time_s ? c_.load_step->factor : 1.0;
    if (c_.condition.load == LoadType::kSpring) return level * spring_rate_ * x_rod;
    return level * peak_ * std::tanh(v_rod / c_.control.constant_load_smoothing_m_s);
  }

  // rod_offset = nut - rod position (backlash play), frozen over a step.
  StateVector derivative(double t, const StateVector& X, std::span<const double> p,
                         double rod_offset, Outputs* out) const {
    const ControllerGains& g = c_.control;
    const Command cmd = command(t);
    const double x_rod = rpr_ * X[kTheta] - rod_offset;
    const double v_rod = rpr_ * X[kOmega];
    const double e = (cmd.v + g.position_gain_1_s * (cmd.x - x_rod)) / rpr_ - X[kOmega];
    const double raw = g.velocity_kp_A_s_rad * e + g.velocity_ki_A_rad * X[kZ];
    const double i_cmd = std::clamp(raw, -g.current_limit_A, g.current_limit_A);
    const bool winding_up = raw != i_cmd && (e > 0.0) == (raw > 0.0);
    const double force = load_force(t, x_rod, v_rod);
    const EmaRates<double> r =
        model_.rates<double>(p, EmaState<double>{X[kTheta], X[kOmega], X[kTw], X[kTn]},
                             EmaInputs<double>{X[kCur], force});
    StateVector d;
    d[kTheta] = r.derivative.theta;
    d[kOmega] = r.derivative.omega;
    d[kTw] = r.derivative.winding_temperature;
    d[kTn] = r.derivative.nut_temperature;
    d[kCur] = (i_cmd - X[kCur]) * (2.0 * M_PI * g.current_bandwidth_hz);
    d[kZ] = winding_up ? 0.0 : e;
    const EmaPower<double>& pw = r.power;
    d[kEel] = pw.electrical;
    d[kEmech] = pw.mechanical;
    d[kEcu] = pw.copper_loss;
    d[kEnut] = pw.screw_loss + pw.friction_loss;
    d[kEcons] = pw.conservative;
    d[kEwamb] = pw.winding_to_ambient;
    d[kEnamb] = pw.nut_to_ambient;
    if (out) {
      out->cmd = cmd;
      out->force = force;
      out->dissipated = pw.screw_loss + pw.friction_loss;
    }
    return d;
  }

  const EmaModel& model() const { return model_; }

 private:
  // RK4 asks for the command at t, t + h/2 (twice) and t + h, and the next step starts at t + h:
  // two remembered times halve the trigonometry.
  Command command(double t) const {
    for (const auto& [time, cmd] : cache_)
      if (time == t) return cmd;
    const Command cmd = motion_command(c_.motion, c_.condition.profile, t);
    cache_[next_slot_] = {t, cmd};
    next_slot_ ^= 1;
    return cmd;
  }
  mutable std::array<std::pair<double, Command>, 2> cache_{{{-1.0, {}}, {-1.0, {}}}};
  mutable int next_slot_ = 0;

  const TestStandConfig& c_;
  EmaModel model_;
  double rpr_, spring_rate_, peak_;
};

// Parameter vectors before and after a component fault's onset.
std::pair<std::vector<double>, std::vector<double>> fault_parameters(const TestStandConfig& c) {
  std::vector<double> after = c.truth.parameters().values();
  std::vector<double> before = after;
  if (!c.component_fault) return {before, after};
  const Effect& e = find_effect(c.component_fault->effect);
  if (!c.truth.has_effect(e.name()))
    throw InputError(
        fmt::format("component fault '{}' is not an effect of the truth model (effects: {})",
                    e.name(), fmt::join(c.truth.effect_names(), ", ")));
  for (const ParameterSpec& s : e.parameters())
    if (!std::isnan(s.absent_value)) before[c.truth.parameters().index(s.name)] = s.absent_value;
  return {before, after};
}

// Warm start: the steady temperatures of one command period's mean losses.
void warm_start(const ClosedLoop& loop, const TestStandConfig& c, std::span<const double> p,
                StateVector& X) {
  const double h = 1.0 / c.fast_rate_hz;
  const auto steps = static_cast<long>(std::lround(c.fast_rate_hz / c.motion.frequency_hz));
  StateVector Y = X;
  for (long k = 0; k < steps; ++k) {
    const double t = k * h;
    Y = rk4_step(
        [&](double s, const StateVector& x) { return loop.derivative(s, x, p, 0.0, nullptr); }, t,
        Y, h);
  }
  const double period = steps * h;
  const double p_cu = (Y[kEcu] - X[kEcu]) / period, p_nut = (Y[kEnut] - X[kEnut]) / period;
  const double rw = p[kWindingThermalResistance], rn = p[kNutThermalResistance];
  const EmaRates<double> r = loop.model().rates<double>(
      p, EmaState<double>{0.0, 0.0, p[kAmbientTemperature] + 1.0, p[kAmbientTemperature]},
      EmaInputs<double>{0.0, 0.0});
  const double g = r.power.winding_to_nut;  // conductance times the 1 K difference
  // [1/rw + g, -g; -g, 1/rn + g] [dTw; dTn] = [p_cu; p_nut]
  const double a = 1.0 / rw + g, b = -g, d = 1.0 / rn + g;
  const double det = a * d - b * b;
  X[kTw] = p[kAmbientTemperature] + (d * p_cu - b * p_nut) / det;
  X[kTn] = p[kAmbientTemperature] + (a * p_nut - b * p_cu) / det;
}

// The run's metadata: the config's, the seed, the truth's effects and any load step.
Metadata run_metadata(const TestStandConfig& c) {
  Metadata meta = c.metadata;
  if (!meta.find("seed")) meta.set("seed", std::to_string(c.seed));
  meta.set("truth_effects", fmt::format("{}", fmt::join(c.truth.effect_names(), " ")));
  if (c.load_step)
    meta.set("load_step", fmt::format("{}:{}", c.load_step->time_s, c.load_step->factor));
  return meta;
}

// The stand's sensors at one fast step: the four accelerometers and three phase currents every
// step, the seven slow channels every `dec`-th; buffered and written to the sink in chunks.
class StandSensors {
 public:
  StandSensors(const TestStandConfig& c, RecordingSink& sink, std::size_t chunk)
      : c_(c),
        sink_(sink),
        chunk_(chunk),
        dec_(static_cast<std::size_t>(c.slow_decimation)),
        noise_(Rng::derive(c.seed, "sensor-noise")),
        vibration_(c.vibration, c.fast_rate_hz, Rng::derive(c.seed, "vibration")) {
    for (auto& v : slow_) v.reserve(chunk / dec_);
    for (auto& v : fast_) v.reserve(chunk);
  }

  // Step k of state X (rod at rod_offset behind the nut), with the loop's outputs at its start.
  void sample(std::size_t k, const StateVector& X, const Outputs& out, double rpr,
              double rod_offset, double spall_crossings) {
    const SensorNoise& sn = c_.noise;
    const double theta = X[kTheta], omega = X[kOmega], current = X[kCur];
    const auto a =
        vibration_.step({theta, omega, current, out.force, out.dissipated, spall_crossings});
    for (std::size_t axis = 0; axis < 4; ++axis) fast_[axis].push_back(a[axis]);
    // Phase currents of a PMSM with i_d = 0 (amplitude-invariant Park): -i_q sin(theta_e - k
    // 2pi/3).
    const int pole_pairs = c_.vibration.pole_pairs;
    const double se = std::sin(pole_pairs * theta), ce = std::cos(pole_pairs * theta);
    const double s120 = std::sqrt(3.0) / 2.0;
    fast_[4].push_back(-current * se + sn.phase_current_A * noise_.normal());
    fast_[5].push_back(-current * (-0.5 * se - s120 * ce) + sn.phase_current_A * noise_.normal());
    fast_[6].push_back(-current * (-0.5 * se + s120 * ce) + sn.phase_current_A * noise_.normal());
    if (k % dec_ == 0) {
      slow_[0].push_back(out.cmd.x);
      slow_[1].push_back(rpr * theta - rod_offset + sn.position_m * noise_.normal());
      slow_[2].push_back(omega + sn.velocity_rad_s * noise_.normal());
      slow_[3].push_back(current + sn.current_A * noise_.normal());
      slow_[4].push_back(out.force + sn.load_N * noise_.normal());
      slow_[5].push_back(X[kTw] + sn.temp_motor_K * noise_.normal());
      slow_[6].push_back(X[kTn] + sn.temp_nut_K * noise_.normal());
    }
    if (fast_[0].size() >= chunk_) flush();
  }

  // Writes what is buffered; the counts of samples written so far.
  void flush() {
    if (fast_[0].empty()) return;
    std::vector<std::span<const double>> s(slow_.begin(), slow_.end()),
        f(fast_.begin(), fast_.end());
    sink_.write(0, s);
    sink_.write(1, f);
    slow_written_ += slow_[0].size();
    fast_written_ += fast_[0].size();
    for (auto& v : slow_) v.clear();
    for (auto& v : fast_) v.clear();
  }
  std::size_t slow_written() const { return slow_written_; }
  std::size_t fast_written() const { return fast_written_; }

 private:
  const TestStandConfig& c_;
  RecordingSink& sink_;
  std::size_t chunk_, dec_;
  Rng noise_;
  VibrationSynthesizer vibration_;
  std::array<std::vector<double>, 7> slow_, fast_;
  std::size_t slow_written_ = 0, fast_written_ = 0;
};

// The rod's play and the impacts over one step from theta to theta_next: the play
// (ParameterRole::kinematic_play) as a play operator (the nut's travel goes into the offset until
// the play is taken up on one side; from then on the rod follows), and how many events of the
// effects that impact the structure (EffectTraits::impacts_the_structure: a spall's ball
// crossings) the balls passed while their amplitude is above 0.
class ContactEvents {
 public:
  explicit ContactEvents(const EmaModel& truth)
      : gap_(truth.kinematic_play() ? truth.kinematic_play()->value : 0.0) {
    for (const Effect* e : truth.effects())
      if (e->traits().impacts_the_structure)
        impacts_.push_back(
            {truth.parameters().index(e->traits().periods_per_rev_parameter),
             truth.parameters().index(parameter_with_role(*e, ParameterRole::amplitude)->name)});
  }

  void step(std::span<const double> p, double rpr, double theta, double theta_next) {
    if (gap_ > 0.0)
      rod_offset_ = std::clamp(rod_offset_ + rpr * (theta_next - theta), -0.5 * gap_, 0.5 * gap_);
    spall_crossings_ = 0.0;
    for (const Impact& i : impacts_)
      if (p[i.amplitude] > 0.0) {
        const double n = p[i.events_per_rev] / (2.0 * M_PI);
        spall_crossings_ += std::floor(n * theta_next) - std::floor(n * theta);
      }
  }
  double rod_offset() const { return rod_offset_; }  ///< nut - rod position [m]
  double spall_crossings() const { return spall_crossings_; }

 private:
  struct Impact {
    std::size_t events_per_rev, amplitude;  // parameter indices
  };
  double gap_;
  std::vector<Impact> impacts_;
  double rod_offset_ = 0.0, spall_crossings_ = 0.0;
};

// The energy integrals of the run and the stored energies' changes from X0 to X.
EnergyLedger energy_ledger(const StateVector& X, const StateVector& X0,
                           const std::vector<double>& p) {
  EnergyLedger e;
  e.electrical = X[kEel];
  e.mechanical = X[kEmech];
  e.copper_loss = X[kEcu];
  e.nut_heat = X[kEnut];
  e.conservative = X[kEcons];
  e.winding_to_ambient = X[kEwamb];
  e.nut_to_ambient = X[kEnamb];
  e.kinetic_change = 0.5 * p[kInertia] * (X[kOmega] * X[kOmega] - X0[kOmega] * X0[kOmega]);
  e.winding_heat_stored = p[kWindingHeatCapacity] * (X[kTw] - X0[kTw]);
  e.nut_heat_stored = p[kNutHeatCapacity] * (X[kTn] - X0[kTn]);
  return e;
}

}  // namespace

TestStandSummary simulate_test_stand(const TestStandConfig& c, RecordingSink& destination) {
  EMADIAG_CHECK(c.fast_rate_hz > 0 && c.slow_decimation >= 1 && c.duration_s > 0, "stand rates");
  const ClosedLoop loop(c);
  const auto [p_before, p_after] = fault_parameters(c);
  const double h = 1.0 / c.fast_rate_hz;
  const auto n_steps = static_cast<std::size_t>(std::llround(c.duration_s * c.fast_rate_hz));
  const auto dec = static_cast<std::size_t>(c.slow_decimation);
  const std::size_t chunk = std::max<std::size_t>(
      dec, static_cast<std::size_t>(std::llround(c.chunk_s * c.fast_rate_hz)) / dec * dec);
  const double onset = c.component_fault ? c.component_fault->onset_s : INFINITY;
  const double rpr = loop.rod_per_radian();

  SensorFaultSink faulty(destination, c.sensor_faults, c.seed, c.duration_s);
  StandSensors sensors(c, faulty, chunk);

  StateVector X = StateVector::Zero();
  X[kTw] = X[kTn] = c.truth.parameters().value("ambient_temperature_K");
  if (c.warm_start) warm_start(loop, c, p_before, X);
  TestStandSummary summary;
  summary.initial_winding_temperature_K = X[kTw];
  summary.initial_nut_temperature_K = X[kTn];
  const StateVector X0 = X;

  faulty.begin(run_metadata(c), test_stand_layouts(c));
  ContactEvents contact(c.truth);
  for (std::size_t k = 0; k < n_steps; ++k) {
    const double t = static_cast<double>(k) * h;
    const std::vector<double>& p = t >= onset ? p_after : p_before;
    Outputs out;
    int stage = 0;
    const StateVector next = rk4_step(
        [&](double s, const StateVector& x) {
          return loop.derivative(s, x, p, contact.rod_offset(), stage++ == 0 ? &out : nullptr);
        },
        t, X, h);
    sensors.sample(k, X, out, rpr, contact.rod_offset(), contact.spall_crossings());
    contact.step(p, rpr, X[kTheta], next[kTheta]);
    X = next;
  }
  sensors.flush();
  faulty.end();

  summary.simulated_s = static_cast<double>(n_steps) * h;
  summary.fast_samples = sensors.fast_written();
  summary.slow_samples = sensors.slow_written();
  summary.energy = energy_ledger(X, X0, p_after);
  return summary;
}

Recording simulate_recording(const TestStandConfig& config) {
  MemoryRecordingSink sink;
  simulate_test_stand(config, sink);
  return std::move(sink.recording());
}

}  // namespace emadiag
