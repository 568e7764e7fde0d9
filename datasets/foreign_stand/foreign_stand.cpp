#include "datasets/foreign_stand/foreign_stand.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <utility>

namespace foreign_stand {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The state vector's slots. Energies are integrated as states so that they are as exact as the
// motion.
enum Slot {
  kTheta,
  kOmega,
  kRodX,
  kRodV,
  kCurrent,
  kTw,
  kTn,
  kTh,
  kFiltPos,
  kFiltPosDot,
  kFiltVel,
  kFiltVelDot,
  kFiltCur,
  kFiltCurDot,
  kFiltLoad,
  kFiltLoadDot,
  kElectrical,
  kLoadWork,
  kCopper,
  kScrewLoss,
  kFriction,
  kCogging,
  kContact,
  kSlots
};
using State = std::array<double, kSlots>;

// The contact spring of the play (rod against nut): stiff against the rod's mass, damped.
constexpr double kContactStiffness_N_m = 3e7;
constexpr double kContactDamping_N_s_m = 6e3;
// Karnopp's stick band for dry friction with stiction [rad/s] and the time constant that holds a
// stuck shaft at rest [s].
constexpr double kStickBand_rad_s = 0.05;
constexpr double kStickRelax_s = 2e-4;
// The constant load's opposing-force switch [m/s].
constexpr double kConstantLoadSmoothing_m_s = 1e-3;
// The speed over which a fault's drag changes sign [rad/s].
constexpr double kFaultDragSpeed_rad_s = 0.3;
constexpr double kGravity_m_s2 = 9.80665;

struct Command {
  double x, v;
};

Command command(const Run& run, double t) {
  const double w = 2 * kPi * run.frequency_hz;
  if (run.profile == Profile::kSine)
    return {run.amplitude_m * std::sin(w * t), run.amplitude_m * w * std::cos(w * t)};
  // a triangle through 0 at t = 0, rising first: period 1/f, peak A at a quarter period
  const double phase = std::fmod(run.frequency_hz * t + 0.25, 1.0);  // 0..1, 0 at -A
  const double speed = 4 * run.amplitude_m * run.frequency_hz;
  if (phase < 0.5) return {-run.amplitude_m + 2 * run.amplitude_m * phase / 0.5, speed};
  return {run.amplitude_m - 2 * run.amplitude_m * (phase - 0.5) / 0.5, -speed};
}

class Plant_ {
 public:
  explicit Plant_(const Config& c)
      : c_(c),
        r_(c.plant.lead_m / (2 * kPi)),
        has_play_(c.hidden.play_m > 0),
        spring_(c.run.peak_load_N / c.run.amplitude_m),
        eta_b_(c.hidden.backdrive_efficiency > 0 ? c.hidden.backdrive_efficiency
                                                 : c.plant.efficiency),
        j_total_(c.plant.inertia_kg_m2 + (has_play_ ? 0.0 : c.plant.rod_mass_kg * r_ * r_)) {}

  double rod_per_radian() const { return r_; }
  double total_inertia() const { return j_total_; }
  bool has_play() const { return has_play_; }

  double load_force(double x_rod, double v_rod) const {
    if (c_.run.load == Load::kSpring) return spring_ * x_rod;
    return c_.run.peak_load_N * std::tanh(v_rod / kConstantLoadSmoothing_m_s);
  }

  // The torque the screw takes from the shaft for a rod force f at shaft speed omega.
  double screw_torque(double f, double omega, bool faulty) const {
    const double tau_l = r_ * f;
    const double p = tau_l * omega;
    const double jam =
        faulty && c_.fault.kind == ComponentFault::kBallJam ? c_.fault.jam_efficiency_factor : 1.0;
    const double drive = tau_l / (jam * c_.plant.efficiency), back = tau_l * jam * eta_b_;
    if (c_.structure.power_flow == PowerFlowSwitch::kSharp) return p >= 0 ? drive : back;
    const double w = 0.5 * (1 + std::tanh(p / c_.structure.power_flow_width_W));
    return w * drive + (1 - w) * back;
  }

  // Dry friction's level at this speed and stroke position (Coulomb, Stribeck excess, the
  // stroke's band), without its sign.
  double dry_level(double omega, double x) const {
    const HiddenEffects& h = c_.hidden;
    const double dx = (x - h.stroke_friction_centre_m) / h.stroke_friction_width_m;
    return h.coulomb_Nm + h.stribeck_Nm * std::exp(-std::abs(omega) / h.stribeck_speed_rad_s) +
           h.stroke_friction_Nm * std::exp(-dx * dx);
  }

  // Dry friction given the torque that acts on the shaft without it (Karnopp with stiction).
  double dry_friction(double omega, double x, double net) const {
    const double level = dry_level(omega, x);
    if (level == 0) return 0;
    if (c_.structure.friction_shape == FrictionShape::kTanh)
      return level * std::tanh(omega / c_.structure.friction_tanh_speed_rad_s);
    if (std::abs(omega) >= kStickBand_rad_s) return level * (omega > 0 ? 1 : -1);
    const double breakaway = c_.structure.stiction_ratio * level;
    if (std::abs(net) <= breakaway) return net + j_total_ * omega / kStickRelax_s;  // stuck
    return breakaway * (net > 0 ? 1 : -1);
  }

  double winding_resistance(double tw) const {
    return c_.plant.winding_resistance_ohm *
           (1 + c_.hidden.resistance_temp_coeff_1_K * (tw - c_.plant.ambient_K));
  }

  // The component fault's drag on the shaft (faulty: after its onset) for a contact force f.
  double fault_drag(double theta, double omega, double f, bool faulty) const {
    const Fault& k = c_.fault;
    if (!faulty || k.kind == ComponentFault::kNone) return 0;
    const double sign = std::tanh(omega / kFaultDragSpeed_rad_s);
    if (k.kind == ComponentFault::kBallJam) return k.jam_drag_Nm * sign;
    const double u = theta * k.spall_events_per_rev / (2 * kPi);
    const double phase = (u - std::floor(u)) / k.spall_pulse_share;
    if (phase >= 1) return 0;
    return k.spall_torque_Nm * std::abs(f) / k.spall_reference_N * 0.5 *
           (1 - std::cos(2 * kPi * phase)) * sign;
  }

  // ds/dt with the held current command i_cmd (faulty: after the fault's onset).
  State rates(const State& s, double i_cmd, bool faulty) const {
    State d{};
    const Mechanics m = mechanics(s, i_cmd, faulty, d);
    const double copper = m.i * m.i * winding_resistance(s[kTw]);
    const double screw_loss = (m.tau_screw - r_ * m.f_contact) * m.omega;
    const double friction = (m.tau_wet + m.tau_dry) * m.omega;
    d[kElectrical] = copper + m.tau_motor * m.omega;
    d[kLoadWork] = m.f_load * m.v_rod;
    d[kCopper] = copper;
    d[kScrewLoss] = screw_loss;
    d[kFriction] = friction;
    d[kCogging] = m.tau_cog * m.omega;
    const double nut_heat = c_.structure.thermal == ThermalTopology::kFrictionHeatsNut
                                ? friction
                                : friction + screw_loss;
    heat(s, copper, nut_heat, d);
    if (c_.sensors.anti_alias_hz > 0) filters(s, m, d);
    return d;
  }

 private:
  // The mechanics of one evaluation: the forces and torques the ledger, the heat and the
  // sensors' filters read.
  struct Mechanics {
    double i, omega, x_rod, v_rod, f_load, f_contact;
    double tau_motor, tau_screw, tau_cog, tau_wet, tau_dry;
  };

  // The shaft, the rod and the current loop's rates into d; what they act with.
  Mechanics mechanics(const State& s, double i_cmd, bool faulty, State& d) const {
    const Plant& p = c_.plant;
    const HiddenEffects& h = c_.hidden;
    Mechanics m{};
    m.omega = s[kOmega];
    const double x_nut = r_ * s[kTheta], v_nut = r_ * m.omega;
    m.x_rod = has_play_ ? s[kRodX] : x_nut, m.v_rod = has_play_ ? s[kRodV] : v_nut;
    m.f_load = load_force(m.x_rod, m.v_rod);
    m.f_contact = m.f_load;
    if (has_play_) {
      const double half = 0.5 * h.play_m, gap = x_nut - m.x_rod;
      const double pen = gap > half ? gap - half : gap < -half ? gap + half : 0.0;
      m.f_contact =
          pen != 0 ? kContactStiffness_N_m * pen + kContactDamping_N_s_m * (v_nut - m.v_rod) : 0.0;
      d[kRodX] = m.v_rod;
      d[kRodV] = (m.f_contact - m.f_load) / p.rod_mass_kg;
      d[kContact] = m.f_contact * (v_nut - m.v_rod);
    }
    m.i = c_.structure.current_loop == CurrentLoop::kStaircase ? i_cmd : s[kCurrent];
    if (c_.structure.current_loop == CurrentLoop::kContinuous)
      d[kCurrent] = 2 * kPi * c_.structure.current_bandwidth_hz * (i_cmd - s[kCurrent]);
    m.tau_motor =
        p.torque_constant_Nm_A * m.i *
        (1.0 + h.torque_ripple_fraction * std::sin(h.torque_ripple_periods_per_rev * s[kTheta] +
                                                   h.torque_ripple_phase_rad));
    m.tau_screw = screw_torque(m.f_contact, m.omega, faulty);
    m.tau_cog =
        h.cogging_Nm * std::sin(h.cogging_periods_per_rev * s[kTheta] + h.cogging_phase_rad);
    m.tau_wet = p.viscous_Nm_s_rad * m.omega + h.churning_drag_Nm_s2 * m.omega * std::abs(m.omega) +
                fault_drag(s[kTheta], m.omega, m.f_contact, faulty);
    const double net = m.tau_motor - m.tau_screw - m.tau_cog - m.tau_wet;
    m.tau_dry = dry_friction(m.omega, m.x_rod, net);
    d[kTheta] = m.omega;
    d[kOmega] = (net - m.tau_dry) / j_total_;
    return m;
  }

  // The winding's and the nut's temperatures (and the housing's, in that topology) into d.
  void heat(const State& s, double copper, double nut_heat, State& d) const {
    const Plant& p = c_.plant;
    const HiddenEffects& h = c_.hidden;
    const double coupling =
        h.winding_nut_resistance_K_W > 0 ? (s[kTw] - s[kTn]) / h.winding_nut_resistance_K_W : 0.0;
    if (c_.structure.thermal == ThermalTopology::kHousingNode) {
      // winding -> housing -> ambient, nut -> housing and -> ambient
      constexpr double kHousingCapacity = 1500, kWindingHousing = 0.25, kHousingAmbient = 0.35,
                       kNutHousing = 0.6;
      const double wh = (s[kTw] - s[kTh]) / kWindingHousing;
      const double nh = (s[kTn] - s[kTh]) / kNutHousing;
      d[kTw] = (copper - wh - coupling) / p.winding_heat_capacity_J_K;
      d[kTh] = (wh + nh - (s[kTh] - p.ambient_K) / kHousingAmbient) / kHousingCapacity;
      d[kTn] = (nut_heat - nh + coupling - (s[kTn] - p.ambient_K) / p.nut_thermal_resistance_K_W) /
               p.nut_heat_capacity_J_K;
    } else {
      d[kTw] = (copper - coupling - (s[kTw] - p.ambient_K) / p.winding_thermal_resistance_K_W) /
               p.winding_heat_capacity_J_K;
      d[kTn] = (nut_heat + coupling - (s[kTn] - p.ambient_K) / p.nut_thermal_resistance_K_W) /
               p.nut_heat_capacity_J_K;
    }
  }

  // The sensors' anti-alias filters: y'' = w^2 (u - y) - sqrt(2) w y'.
  void filters(const State& s, const Mechanics& m, State& d) const {
    const double w = 2 * kPi * c_.sensors.anti_alias_hz;
    const auto filter = [&](int y, double u) {
      d[y] = s[y + 1];
      d[y + 1] = w * w * (u - s[y]) - std::sqrt(2.0) * w * s[y + 1];
    };
    filter(kFiltPos, m.x_rod);
    filter(kFiltVel, m.omega);
    filter(kFiltCur, m.i);
    filter(kFiltLoad, m.f_load);
  }

  const Config& c_;
  double r_;
  bool has_play_;
  double spring_, eta_b_, j_total_;
};

// Gaussian draws by Box-Muller from mt19937_64, whose output the C++ standard fixes.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : g_(seed) {}
  double operator()() {
    if (have_) return have_ = false, spare_;
    const double u1 = (static_cast<double>(g_() >> 11) + 0.5) * 0x1p-53;
    const double u2 = static_cast<double>(g_() >> 11) * 0x1p-53;
    const double m = std::sqrt(-2 * std::log(u1));
    spare_ = m * std::sin(2 * kPi * u2), have_ = true;
    return m * std::cos(2 * kPi * u2);
  }

 private:
  std::mt19937_64 g_;
  bool have_ = false;
  double spare_ = 0;
};

double quantized(double v, double lsb) {
  return lsb > 0 ? lsb * std::round(v / lsb) : v;
}

void check(const Config& c) {
  const Run& r = c.run;
  if (!(r.seconds > 0 && r.sample_rate_hz > 0 && r.substeps >= 2 && r.controller_rate_hz > 0 &&
        r.amplitude_m > 0 && r.frequency_hz > 0))
    throw std::invalid_argument("foreign_stand: run settings must be positive (substeps >= 2)");
  const double skews[] = {c.sensors.current_skew_samples, c.sensors.load_skew_samples};
  for (double s : skews)
    if (s < 0 || s > 1) throw std::invalid_argument("foreign_stand: a skew is 0-1 samples");
  if (c.fast.per_sample < 0 || (c.fast.per_sample > 0 && r.substeps % c.fast.per_sample != 0))
    throw std::invalid_argument("foreign_stand: fast.per_sample must divide run.substeps");
  const Fault& f = c.fault;
  if (!(f.onset_s >= 0 && f.jam_efficiency_factor > 0 && f.jam_efficiency_factor <= 1 &&
        f.spall_events_per_rev > 0 && f.spall_pulse_share > 0 && f.spall_pulse_share <= 1 &&
        f.spall_reference_N > 0))
    throw std::invalid_argument(
        "foreign_stand: a fault's onset >= 0, jam factor in (0, 1], spall settings positive");
}

// One structural mode at the fast rate: y[n] = a1 y[n-1] + a2 y[n-2] + b x[n], b chosen so that
// unit white input gives unit output variance.
class StructuralMode {
 public:
  StructuralMode(double hz, double damping, double rate_hz) {
    const double w = 2 * kPi * hz / rate_hz, r = std::exp(-damping * w);
    a1_ = 2 * r * std::cos(w), a2_ = -r * r;
    const double variance = (1 + r * r) / ((1 - r * r) * ((1 + r * r) * (1 + r * r) - a1_ * a1_));
    b_ = 1 / std::sqrt(variance);
  }
  double gain() const { return b_; }
  double step(double x) {
    const double y = a1_ * y1_ + a2_ * y2_ + b_ * x;
    y2_ = y1_, y1_ = y;
    return y;
  }

 private:
  double a1_ = 0, a2_ = 0, b_ = 0, y1_ = 0, y2_ = 0;
};

}  // namespace

namespace {

// One run of the stand: the plant's state, the cascaded controller, the sensors' noise and the
// chunks the samples go to, stepped by Heun's method at the run's substep.
class Stand {
 public:
  Stand(const Config& c, double chunk_s, const std::function<void(Record&&)>& emit)
      : c_(c),
        plant_(c),
        run_(c.run),
        h_(1.0 / (run_.sample_rate_hz * run_.substeps)),
        n_samples_(static_cast<long>(std::llround(run_.seconds * run_.sample_rate_hz))),
        chunk_samples_(std::max(1L, std::lround(chunk_s * run_.sample_rate_hz))),
        skew_current_(
            static_cast<int>(std::lround(c.sensors.current_skew_samples * run_.substeps))),
        skew_load_(static_cast<int>(std::lround(c.sensors.load_skew_samples * run_.substeps))),
        steps_per_control_(std::max(1L, std::lround(1.0 / (run_.controller_rate_hz * h_)))),
        steps_per_fast_(c.fast.per_sample > 0 ? run_.substeps / c.fast.per_sample : 0),
        noise_(run_.seed),
        fast_noise_(run_.seed ^ 0x9e3779b97f4a7c15ULL),
        mode_(c.fast.mode_hz, c.fast.mode_damping, run_.sample_rate_hz * c.fast.per_sample),
        emit_(emit) {
    // gains of a velocity loop at 40 Hz, its integral at 8 Hz, and a position loop at 6 Hz
    kv_ = 2 * kPi * 40 * plant_.total_inertia() / c.plant.torque_constant_Nm_A;
    ki_ = kv_ * 2 * kPi * 8, kp_ = 2 * kPi * 6;
    s_[kTw] = c.plant.ambient_K + 9;
    s_[kTn] = c.plant.ambient_K + 4;
    s_[kTh] = c.plant.ambient_K + 5;
    if (c.sensors.anti_alias_hz > 0) s_[kFiltPos] = x_rod(), s_[kFiltVel] = s_[kOmega];
    open_chunk(0);
  }

  void run() {
    const long n_steps = n_samples_ * run_.substeps + std::max(skew_current_, skew_load_);
    for (long step = 0; step <= n_steps; ++step) {
      sample(step);
      if (step % steps_per_control_ == 0) control(step * h_);
      const bool faulty = c_.fault.kind != ComponentFault::kNone && step * h_ >= c_.fault.onset_s;
      const State k1 = plant_.rates(s_, i_cmd_, faulty);
      if (steps_per_fast_ > 0 && step % steps_per_fast_ == 0) sample_fast(step, k1);
      if (step == n_steps) break;
      heun_step(k1, faulty);
    }
  }

 private:
  double x_rod() const {
    return plant_.has_play() ? s_[kRodX] : plant_.rod_per_radian() * s_[kTheta];
  }
  double v_rod() const {
    return plant_.has_play() ? s_[kRodV] : plant_.rod_per_radian() * s_[kOmega];
  }
  // A sensor's reading of `raw`, through its anti-alias filter's state where there is one.
  double measured(int filtered, double raw) const {
    return c_.sensors.anti_alias_hz > 0 ? s_[filtered] : raw;
  }
  // The sample index that step `step` records with a skew of `skew` substeps, or -1.
  long sample_at(long step, int skew) const {
    const long k = step - skew;
    return (k >= 0 && k % run_.substeps == 0 && k / run_.substeps < n_samples_) ? k / run_.substeps
                                                                                : -1;
  }
  // The open chunk's slot of slow sample k.
  std::size_t slot(long k) const {
    const long u = k - chunk_.first_sample;
    if (u < 0 || u >= static_cast<long>(chunk_.position_m.size()))
      throw std::logic_error("foreign_stand: sample " + std::to_string(k) + " outside its chunk");
    return static_cast<std::size_t>(u);
  }

  void open_chunk(long first) {
    const long n = std::min(chunk_samples_, n_samples_ - first);
    chunk_ = Record{};
    chunk_.sample_rate_hz = run_.sample_rate_hz;
    chunk_.fast_rate_hz = steps_per_fast_ > 0 ? run_.sample_rate_hz * c_.fast.per_sample : 0;
    chunk_.first_sample = first;
    for (auto* v : {&chunk_.position_cmd_m, &chunk_.position_m, &chunk_.velocity_rad_s,
                    &chunk_.current_A, &chunk_.load_N, &chunk_.temp_motor_K, &chunk_.temp_nut_K})
      v->assign(static_cast<std::size_t>(std::max(0L, n)), 0.0);
    if (steps_per_fast_ > 0)
      for (auto* v : {&chunk_.accel_x, &chunk_.accel_y, &chunk_.accel_z, &chunk_.accel_nut,
                      &chunk_.phase_a, &chunk_.phase_b, &chunk_.phase_c})
        v->assign(static_cast<std::size_t>(std::max(0L, n) * c_.fast.per_sample), 0.0);
  }
  // Whether the open chunk holds all its samples once step `step` has taken its skewed ones (the
  // current and load of an earlier sample) and before it takes the others: its last sample's
  // were taken at earlier steps, its skewed ones by this one, its fast ones before it.
  bool chunk_complete(long step) const {
    const long end = chunk_.first_sample + static_cast<long>(chunk_.position_m.size());
    const long last = (end - 1) * run_.substeps;
    long ready = std::max(last + 1, last + std::max(skew_current_, skew_load_));
    if (steps_per_fast_ > 0) ready = std::max(ready, end * run_.substeps - steps_per_fast_ + 1);
    return chunk_.first_sample < n_samples_ && step >= ready;
  }
  void close_chunk() {
    const long next = chunk_.first_sample + static_cast<long>(chunk_.position_m.size());
    if (next >= n_samples_) ledger(chunk_);
    emit_(std::move(chunk_));
    open_chunk(next);
  }

  // Position, speed and temperatures at k M, current and load at k M + their skews. The noise is
  // drawn in that order whatever the chunks; the samples of the open chunk (a skewed one of an
  // earlier k) are stored first, so that a chunk they complete is handed over before the next
  // one's first sample goes in.
  void sample(long step) {
    const double t = step * h_;
    const bool q = c_.sensors.quantize;
    const double i_now =
        c_.structure.current_loop == CurrentLoop::kStaircase ? i_cmd_ : s_[kCurrent];
    struct Taken {
      std::vector<double> Record::*channel;
      long k;
      double value;
    };
    Taken taken[7];
    int n = 0;
    if (const long k = sample_at(step, 0); k >= 0) {
      taken[n++] = {&Record::position_cmd_m, k, command(run_, t).x};
      taken[n++] = {&Record::position_m, k,
                    quantized(measured(kFiltPos, x_rod()) + c_.sensors.position_noise_m * noise_(),
                              q ? 5e-6 : 0)};
      taken[n++] = {
          &Record::velocity_rad_s, k,
          quantized(measured(kFiltVel, s_[kOmega]) + c_.sensors.velocity_noise_rad_s * noise_(),
                    q ? 0.05 : 0)};
      taken[n++] = {&Record::temp_motor_K, k,
                    quantized(s_[kTw] + c_.sensors.temp_motor_noise_K * noise_(), q ? 0.1 : 0)};
      taken[n++] = {&Record::temp_nut_K, k,
                    quantized(s_[kTn] + c_.sensors.temp_nut_noise_K * noise_(), q ? 0.1 : 0)};
    }
    if (const long k = sample_at(step, skew_current_); k >= 0)
      taken[n++] = {&Record::current_A, k,
                    quantized(measured(kFiltCur, i_now) + c_.sensors.current_noise_A * noise_(),
                              q ? 0.02 : 0)};
    if (const long k = sample_at(step, skew_load_); k >= 0)
      taken[n++] = {&Record::load_N, k,
                    quantized(measured(kFiltLoad, plant_.load_force(x_rod(), v_rod())) +
                                  c_.sensors.load_noise_N * noise_(),
                              q ? 10.0 : 0)};
    const long end = chunk_.first_sample + static_cast<long>(chunk_.position_m.size());
    for (int j = 0; j < n; ++j)
      if (taken[j].k < end) (chunk_.*taken[j].channel)[slot(taken[j].k)] = taken[j].value;
    while (chunk_complete(step)) close_chunk();
    for (int j = 0; j < n; ++j)
      if (taken[j].k >= end) (chunk_.*taken[j].channel)[slot(taken[j].k)] = taken[j].value;
  }

  // The accelerometers and phase currents at fast sample step / steps_per_fast_, from the state
  // and its rates k1 (the power dissipated in the screw and friction).
  void sample_fast(long step, const State& k1) {
    const long j = step / steps_per_fast_ - chunk_.first_sample * c_.fast.per_sample;
    if (j < 0 || j >= static_cast<long>(chunk_.accel_x.size())) return;
    const auto u = static_cast<std::size_t>(j);
    const FastChannels& f = c_.fast;
    const double theta = s_[kTheta], omega = s_[kOmega];
    const double force = std::abs(plant_.load_force(x_rod(), v_rod()));
    const double i = c_.structure.current_loop == CurrentLoop::kStaircase ? i_cmd_ : s_[kCurrent];
    // impacts: the balls that crossed the spall since the last fast sample
    const double crossings = theta * c_.fault.spall_events_per_rev / (2 * kPi);
    double impact = 0;
    if (c_.fault.kind == ComponentFault::kSpall && step * h_ >= c_.fault.onset_s)
      impact = std::abs(std::floor(crossings) - std::floor(last_crossings_)) * f.spall_impact_g *
               force / c_.fault.spall_reference_N / mode_.gain();
    last_crossings_ = crossings;
    const double dissipated = std::max(0.0, k1[kScrewLoss] + k1[kFriction]);
    const double structure =
        mode_.step(f.excitation_g_per_sqrt_W * std::sqrt(dissipated) * fast_noise_() + impact);
    const double tone = f.ball_pass_g * std::abs(omega) / 100 *
                        (1 + force / f.ball_pass_reference_N) *
                        std::sin(f.ball_pass_per_rev * theta);
    double* axes[] = {&chunk_.accel_x[u], &chunk_.accel_y[u], &chunk_.accel_z[u],
                      &chunk_.accel_nut[u]};
    for (int a = 0; a < 4; ++a)
      *axes[a] = kGravity_m_s2 * (f.gains[a] * (tone + structure) + f.noise_g * fast_noise_());
    const double e = f.pole_pairs * theta;
    chunk_.phase_a[u] = i * std::cos(e) + f.phase_noise_A * fast_noise_();
    chunk_.phase_b[u] = i * std::cos(e - 2 * kPi / 3) + f.phase_noise_A * fast_noise_();
    chunk_.phase_c[u] = i * std::cos(e + 2 * kPi / 3) + f.phase_noise_A * fast_noise_();
  }

  // The position loop and the velocity PI at a controller update (time t), with anti-wind-up.
  void control(double t) {
    constexpr double kCurrentLimit_A = 40;
    const double t_control = steps_per_control_ * h_;
    const Command cmd = command(run_, t);
    const double omega_cmd = (cmd.v + kp_ * (cmd.x - x_rod())) / plant_.rod_per_radian();
    const double e = omega_cmd - s_[kOmega];
    const double unclamped = kv_ * e + ki_ * (z_ + e * t_control);
    i_cmd_ = std::clamp(unclamped, -kCurrentLimit_A, kCurrentLimit_A);
    if (unclamped == i_cmd_) z_ += e * t_control;  // no wind-up
  }

  void heun_step(const State& k1, bool faulty) {
    State mid;
    for (int j = 0; j < kSlots; ++j) mid[j] = s_[j] + h_ * k1[j];
    const State k2 = plant_.rates(mid, i_cmd_, faulty);
    for (int j = 0; j < kSlots; ++j) s_[j] += 0.5 * h_ * (k1[j] + k2[j]);
  }

  // The energy ledger's integrals and the kinetic energy at the end, into the last chunk.
  void ledger(Record& out) const {
    out.electrical_J = s_[kElectrical];
    out.load_work_J = s_[kLoadWork];
    out.copper_J = s_[kCopper];
    out.screw_loss_J = s_[kScrewLoss];
    out.friction_J = s_[kFriction];
    out.cogging_J = s_[kCogging];
    out.contact_J = s_[kContact];
    const double v = v_rod();
    out.kinetic_change_J = 0.5 * plant_.total_inertia() * s_[kOmega] * s_[kOmega] +
                           (plant_.has_play() ? 0.5 * c_.plant.rod_mass_kg * v * v : 0.0);
  }

  const Config& c_;
  const Plant_ plant_;
  const Run& run_;
  const double h_;
  const long n_samples_, chunk_samples_;
  const int skew_current_, skew_load_;
  const long steps_per_control_, steps_per_fast_;
  double kv_ = 0, ki_ = 0, kp_ = 0;
  State s_{};
  double z_ = 0, i_cmd_ = 0, last_crossings_ = 0;
  Gaussian noise_, fast_noise_;
  StructuralMode mode_;
  const std::function<void(Record&&)>& emit_;
  Record chunk_;
};

// Appends a chunk to a whole run: its samples after the run's, its scalars (rates, ledger)
// replacing the run's.
void append(Record& whole, Record&& part) {
  static constexpr std::vector<double> Record::*kChannels[] = {
      &Record::position_cmd_m, &Record::position_m,   &Record::velocity_rad_s, &Record::current_A,
      &Record::load_N,         &Record::temp_motor_K, &Record::temp_nut_K,     &Record::accel_x,
      &Record::accel_y,        &Record::accel_z,      &Record::accel_nut,      &Record::phase_a,
      &Record::phase_b,        &Record::phase_c};
  for (auto ch : kChannels) {
    std::vector<double>& to = whole.*ch;
    to.insert(to.end(), (part.*ch).begin(), (part.*ch).end());
    part.*ch = std::move(to);
  }
  part.first_sample = 0;
  whole = std::move(part);
}

}  // namespace

double Record::energy_imbalance() const {
  const double out = load_work_J + copper_J + screw_loss_J + friction_J + kinetic_change_J +
                     cogging_J + contact_J;
  return std::abs(electrical_J - out) / std::abs(electrical_J);
}

void simulate(const Config& c, double chunk_s, const std::function<void(Record&&)>& chunk) {
  check(c);
  if (!(chunk_s > 0)) throw std::invalid_argument("foreign_stand: chunk_s must be positive");
  Stand(c, chunk_s, chunk).run();
}

Record simulate(const Config& c) {
  Record whole;
  simulate(c, c.run.seconds + 1, [&](Record&& part) { append(whole, std::move(part)); });
  return whole;
}

void write_csv(const Record& rec, const std::string& path,
               const std::vector<std::pair<std::string, std::string>>& metadata) {
  const std::string part = path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "w");
  if (!f) throw std::runtime_error("foreign_stand: cannot write " + part);
  for (const auto& [k, v] : metadata) std::fprintf(f, "# %s: %s\n", k.c_str(), v.c_str());
  std::fprintf(f,
               "time_s,position_cmd_mm,position_mm,velocity_rad_s,current_A,load_N,temp_motor_C,"
               "temp_nut_C\n");
  for (std::size_t k = 0; k < rec.position_m.size(); ++k)
    std::fprintf(f, "%.12f,%.6f,%.6f,%.6f,%.6f,%.4f,%.5f,%.5f\n",
                 static_cast<double>(k) / rec.sample_rate_hz, 1e3 * rec.position_cmd_m[k],
                 1e3 * rec.position_m[k], rec.velocity_rad_s[k], rec.current_A[k], rec.load_N[k],
                 rec.temp_motor_K[k] - 273.15, rec.temp_nut_K[k] - 273.15);
  const bool ok = std::fclose(f) == 0;
  if (!ok || std::rename(part.c_str(), path.c_str()) != 0)
    throw std::runtime_error("foreign_stand: cannot write " + path);
}

}  // namespace foreign_stand
