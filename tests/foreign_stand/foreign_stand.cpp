#include "tests/foreign_stand/foreign_stand.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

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
  double screw_torque(double f, double omega) const {
    const double tau_l = r_ * f;
    const double p = tau_l * omega;
    const double drive = tau_l / c_.plant.efficiency, back = tau_l * eta_b_;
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

  // ds/dt at time t with the held current command i_cmd.
  State rates(const State& s, double i_cmd) const {
    const Plant& p = c_.plant;
    const HiddenEffects& h = c_.hidden;
    State d{};
    const double omega = s[kOmega];
    const double x_nut = r_ * s[kTheta], v_nut = r_ * omega;
    const double x_rod = has_play_ ? s[kRodX] : x_nut, v_rod = has_play_ ? s[kRodV] : v_nut;
    const double f_load = load_force(x_rod, v_rod);
    double f_contact = f_load;
    if (has_play_) {
      const double half = 0.5 * h.play_m, gap = x_nut - x_rod;
      const double pen = gap > half ? gap - half : gap < -half ? gap + half : 0.0;
      f_contact =
          pen != 0 ? kContactStiffness_N_m * pen + kContactDamping_N_s_m * (v_nut - v_rod) : 0.0;
      d[kRodX] = v_rod;
      d[kRodV] = (f_contact - f_load) / p.rod_mass_kg;
      d[kContact] = f_contact * (v_nut - v_rod);
    }
    const double i = c_.structure.current_loop == CurrentLoop::kStaircase ? i_cmd : s[kCurrent];
    if (c_.structure.current_loop == CurrentLoop::kContinuous)
      d[kCurrent] = 2 * kPi * c_.structure.current_bandwidth_hz * (i_cmd - s[kCurrent]);
    const double tau_motor =
        p.torque_constant_Nm_A * i *
        (1.0 + h.torque_ripple_fraction * std::sin(h.torque_ripple_periods_per_rev * s[kTheta] +
                                                   h.torque_ripple_phase_rad));
    const double tau_screw = screw_torque(f_contact, omega);
    const double tau_cog =
        h.cogging_Nm * std::sin(h.cogging_periods_per_rev * s[kTheta] + h.cogging_phase_rad);
    const double tau_wet =
        p.viscous_Nm_s_rad * omega + h.churning_drag_Nm_s2 * omega * std::abs(omega);
    const double net = tau_motor - tau_screw - tau_cog - tau_wet;
    const double tau_dry = dry_friction(omega, x_rod, net);
    d[kTheta] = omega;
    d[kOmega] = (net - tau_dry) / j_total_;

    const double r_w = winding_resistance(s[kTw]);
    const double copper = i * i * r_w;
    const double screw_loss = (tau_screw - r_ * f_contact) * omega;
    const double friction = (tau_wet + tau_dry) * omega;
    d[kElectrical] = copper + tau_motor * omega;
    d[kLoadWork] = f_load * v_rod;
    d[kCopper] = copper;
    d[kScrewLoss] = screw_loss;
    d[kFriction] = friction;
    d[kCogging] = tau_cog * omega;

    const double nut_heat = c_.structure.thermal == ThermalTopology::kFrictionHeatsNut
                                ? friction
                                : friction + screw_loss;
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

    // the sensors' anti-alias filters: y'' = w^2 (u - y) - sqrt(2) w y'
    if (c_.sensors.anti_alias_hz > 0) {
      const double w = 2 * kPi * c_.sensors.anti_alias_hz;
      const auto filter = [&](int y, double u) {
        d[y] = s[y + 1];
        d[y + 1] = w * w * (u - s[y]) - std::sqrt(2.0) * w * s[y + 1];
      };
      filter(kFiltPos, x_rod);
      filter(kFiltVel, omega);
      filter(kFiltCur, i);
      filter(kFiltLoad, f_load);
    }
    return d;
  }

 private:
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
}

}  // namespace

Record simulate(const Config& c) {
  check(c);
  const Plant_ plant(c);
  const Run& run = c.run;
  const double h = 1.0 / (run.sample_rate_hz * run.substeps);
  const auto n_samples = static_cast<long>(std::llround(run.seconds * run.sample_rate_hz));
  const int skew_current =
      static_cast<int>(std::lround(c.sensors.current_skew_samples * run.substeps));
  const int skew_load = static_cast<int>(std::lround(c.sensors.load_skew_samples * run.substeps));
  const long n_steps = n_samples * run.substeps + std::max(skew_current, skew_load);
  const long steps_per_control = std::max(1L, std::lround(1.0 / (run.controller_rate_hz * h)));
  const double t_control = steps_per_control * h;

  // gains of a velocity loop at 40 Hz, its integral at 8 Hz, and a position loop at 6 Hz
  const double r = plant.rod_per_radian();
  const double kv = 2 * kPi * 40 * plant.total_inertia() / c.plant.torque_constant_Nm_A;
  const double ki = kv * 2 * kPi * 8, kp = 2 * kPi * 6;
  constexpr double kCurrentLimit_A = 40;

  State s{};
  s[kTw] = c.plant.ambient_K + 9;
  s[kTn] = c.plant.ambient_K + 4;
  s[kTh] = c.plant.ambient_K + 5;
  double z = 0, i_cmd = 0;

  Record out;
  out.sample_rate_hz = run.sample_rate_hz;
  const auto n = static_cast<std::size_t>(n_samples);
  for (auto* v : {&out.position_cmd_m, &out.position_m, &out.velocity_rad_s, &out.current_A,
                  &out.load_N, &out.temp_motor_K, &out.temp_nut_K})
    v->assign(n, 0.0);
  const bool aa = c.sensors.anti_alias_hz > 0, q = c.sensors.quantize;
  const auto measured = [&](int filtered, double raw) { return aa ? s[filtered] : raw; };
  double i_now = 0;  // the current the plant carries at this step
  const auto x_rod_of = [&] { return plant.has_play() ? s[kRodX] : r * s[kTheta]; };
  const auto v_rod_of = [&] { return plant.has_play() ? s[kRodV] : r * s[kOmega]; };
  if (aa) s[kFiltPos] = x_rod_of(), s[kFiltVel] = s[kOmega];

  Gaussian noise(run.seed);
  for (long step = 0; step <= n_steps; ++step) {
    const double t = step * h;
    i_now = c.structure.current_loop == CurrentLoop::kStaircase ? i_cmd : s[kCurrent];
    // sample: position, speed and temperatures at k M, current and load at k M + their skews
    const auto sample_at = [&](int skew) -> long {
      const long k = step - skew;
      return (k >= 0 && k % run.substeps == 0 && k / run.substeps < n_samples) ? k / run.substeps
                                                                               : -1;
    };
    if (const long k = sample_at(0); k >= 0) {
      const auto u = static_cast<std::size_t>(k);
      out.position_cmd_m[u] = command(run, t).x;
      out.position_m[u] = quantized(
          measured(kFiltPos, x_rod_of()) + c.sensors.position_noise_m * noise(), q ? 5e-6 : 0);
      out.velocity_rad_s[u] = quantized(
          measured(kFiltVel, s[kOmega]) + c.sensors.velocity_noise_rad_s * noise(), q ? 0.05 : 0);
      out.temp_motor_K[u] = quantized(s[kTw] + c.sensors.temp_motor_noise_K * noise(), q ? 0.1 : 0);
      out.temp_nut_K[u] = quantized(s[kTn] + c.sensors.temp_nut_noise_K * noise(), q ? 0.1 : 0);
    }
    if (const long k = sample_at(skew_current); k >= 0)
      out.current_A[static_cast<std::size_t>(k)] =
          quantized(measured(kFiltCur, i_now) + c.sensors.current_noise_A * noise(), q ? 0.02 : 0);
    if (const long k = sample_at(skew_load); k >= 0)
      out.load_N[static_cast<std::size_t>(k)] =
          quantized(measured(kFiltLoad, plant.load_force(x_rod_of(), v_rod_of())) +
                        c.sensors.load_noise_N * noise(),
                    q ? 10.0 : 0);
    if (step == n_steps) break;

    if (step % steps_per_control == 0) {
      const Command cmd = command(run, t);
      const double omega_cmd = (cmd.v + kp * (cmd.x - x_rod_of())) / r;
      const double e = omega_cmd - s[kOmega];
      const double unclamped = kv * e + ki * (z + e * t_control);
      i_cmd = std::clamp(unclamped, -kCurrentLimit_A, kCurrentLimit_A);
      if (unclamped == i_cmd) z += e * t_control;  // no wind-up
    }
    // Heun's method
    const State k1 = plant.rates(s, i_cmd);
    State mid;
    for (int j = 0; j < kSlots; ++j) mid[j] = s[j] + h * k1[j];
    const State k2 = plant.rates(mid, i_cmd);
    for (int j = 0; j < kSlots; ++j) s[j] += 0.5 * h * (k1[j] + k2[j]);
  }
  out.electrical_J = s[kElectrical];
  out.load_work_J = s[kLoadWork];
  out.copper_J = s[kCopper];
  out.screw_loss_J = s[kScrewLoss];
  out.friction_J = s[kFriction];
  out.cogging_J = s[kCogging];
  out.contact_J = s[kContact];
  const double v_rod = v_rod_of();
  out.kinetic_change_J = 0.5 * plant.total_inertia() * s[kOmega] * s[kOmega] +
                         (plant.has_play() ? 0.5 * c.plant.rod_mass_kg * v_rod * v_rod : 0.0);
  return out;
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
