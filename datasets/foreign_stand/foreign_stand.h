#pragma once
// A second EMA test stand, written apart from emadiag's own: it shares no code with lib/model or
// datasets/ (no EmaModel, no catalog, no RK4 of lib/numerics), only the recording CSV contract
// (doc/datasets.md) through which any user's rig reaches emadiag. Its purpose is to be *unlike*
// the base model where real rigs are: the workbench is judged on it (doc/workbench.md).
//
// Plant, on the motor shaft (SI; x rod position, theta shaft angle, l lead, r = l / 2 pi):
//   J omega' = K_t i - tau_screw(F_c, omega) - tau_fric(omega, x) - tau_cog(theta) - J_r omega'
//   tau_screw: tau_L = r F_c; power P = tau_L omega; driving (P > 0) tau_L / eta_d, back-driven
//              tau_L eta_b; the switch sharp (a sign) or smooth (a tanh over P_w watts)
//   F_c       the force the nut pushes the rod with: the load force F plus the rod's inertia when
//             rigid; with play, a stiff contact (k_c, c_c) across a gap g whose flank the load
//             force chooses (the rod, of mass m_r, crosses the gap when F changes sign)
//   current   continuous first-order loop i' = 2 pi f_c (i_cmd - i), or a staircase (i = i_cmd
//             held between controller updates)
//   control   discrete at f_ctrl: position P with velocity feed-forward, velocity PI, limit
//   load      constant F0 tanh(v / v_eps) opposing motion, or a spring k x
//   thermal   two nodes as emadiag's base, or: nut heated by friction alone (the screw's
//             efficiency loss leaves through the shaft), or a housing node between winding, nut
//             and ambient (a winding-to-nut path); temperatures start off their steady state
//   faults    from an onset: a jammed ball return (the screw's efficiency times a factor in both
//             directions, and the skidding balls' dry drag), or a spalled raceway (a drag pulse, a
//             raised cosine in the shaft angle, each time a ball crosses the flaw, in proportion
//             to the force the balls carry)
// Sensors: Gaussian noise (its own Box-Muller on mt19937_64), an optional 2nd-order Butterworth
// anti-alias filter, an optional ADC quantization, and a per-channel skew in samples.
// Fast channels (optional, `fast.per_sample` per sample, 24 kHz at 3 kHz): four accelerometers
// and the three phase currents. Each accelerometer sees the ball-pass tone (its amplitude rising
// with speed and carried force), white excitation in proportion to the square root of the
// dissipated power and the spall's impacts, both through one structural mode, and its own noise;
// the phase currents are the torque-producing current at the electrical angle, with noise. Their
// noise is drawn from a stream of its own, so a run's slow channels are the same with or without.
// Integrator: Heun's method (RK2) at `substeps` per sample.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace foreign_stand {

enum class Profile { kSine, kTriangle };
enum class Load { kSpring, kConstant };
enum class CurrentLoop { kContinuous, kStaircase };
enum class PowerFlowSwitch { kSmooth, kSharp };
enum class FrictionShape { kTanh, kStiction };
enum class ThermalTopology { kTwoNode, kFrictionHeatsNut, kHousingNode };

/// The actuator's physical parameters (SI), deliberately not emadiag's defaults.
struct Plant {
  double lead_m = 0.004;
  double torque_constant_Nm_A = 0.36;
  double inertia_kg_m2 = 3.1e-4;
  double efficiency = 0.85;
  double viscous_Nm_s_rad = 2.0e-3;
  double winding_resistance_ohm = 0.42;
  double winding_heat_capacity_J_K = 450;
  double winding_thermal_resistance_K_W = 0.45;
  double nut_heat_capacity_J_K = 700;
  double nut_thermal_resistance_K_W = 0.18;
  double ambient_K = 295.0;
  double rod_mass_kg = 3.0;  ///< moves with the nut unless there is play
};

/// Effects hidden in the truth; a zero amplitude is absent. Names in comments are the catalog's
/// closest effect (what explain should name), or "outside" for effects the catalog lacks.
struct HiddenEffects {
  double coulomb_Nm = 0;   ///< coulomb_friction
  double stribeck_Nm = 0;  ///< stribeck_friction: excess exp(-|omega| / omega_s)
  double stribeck_speed_rad_s = 4.0;
  double backdrive_efficiency = 0;  ///< efficiency_asymmetry (0: equal to the drive one)
  double play_m = 0;                ///< backlash, force-decided
  double cogging_Nm = 0;            ///< cogging_torque, A sin(N theta + phi)
  double cogging_periods_per_rev = 24, cogging_phase_rad = 0.7;
  double resistance_temp_coeff_1_K = 0;   ///< winding_resistance_temperature
  double winding_nut_resistance_K_W = 0;  ///< thermal_coupling (0: none)
  double churning_drag_Nm_s2 = 0;         ///< churning_drag: tau = c omega |omega|
  double stroke_friction_Nm = 0;          ///< outside: dry friction on a band of the stroke
  double stroke_friction_centre_m = 0.008, stroke_friction_width_m = 0.004;
  /// outside: the motor's torque ripple, K_t i (1 + a sin(N theta + phi)), a share a of the
  /// electromagnetic torque (back-EMF harmonics), unlike cogging in proportion to the current
  double torque_ripple_fraction = 0;
  double torque_ripple_periods_per_rev = 18, torque_ripple_phase_rad = 0.3;
};

struct Structure {
  CurrentLoop current_loop = CurrentLoop::kContinuous;
  double current_bandwidth_hz = 2000;
  PowerFlowSwitch power_flow = PowerFlowSwitch::kSmooth;
  double power_flow_width_W = 5.0;
  FrictionShape friction_shape = FrictionShape::kTanh;
  double friction_tanh_speed_rad_s = 0.3;
  double stiction_ratio = 1.4;  ///< breakaway over sliding friction, with kStiction
  ThermalTopology thermal = ThermalTopology::kTwoNode;
};

struct Sensors {
  double position_noise_m = 4e-6, velocity_noise_rad_s = 0.08, current_noise_A = 0.04;
  double load_noise_N = 15, temp_motor_noise_K = 0.05, temp_nut_noise_K = 0.08;
  double anti_alias_hz = 0;  ///< 0: no filter
  bool quantize = false;     ///< 12-bit converters over each channel's range
  double current_skew_samples = 0, load_skew_samples = 0;  ///< sampled late by this much
};

enum class ComponentFault { kNone, kBallJam, kSpall };

/// A component fault of the mechanics, from onset_s on.
struct Fault {
  ComponentFault kind = ComponentFault::kNone;
  double onset_s = 0;
  double jam_efficiency_factor = 0.75;  ///< on both directions' efficiency
  double jam_drag_Nm = 0.03;            ///< the skidding balls' dry drag
  double spall_torque_Nm = 0.12;        ///< a crossing's peak drag at spall_reference_N carried
  double spall_reference_N = 5000;
  double spall_events_per_rev = 6.6;  ///< balls crossing the flaw per shaft revolution
  double spall_pulse_share = 0.3;     ///< of the spacing between crossings a pulse lasts
};

/// The accelerometers and phase currents, sampled `per_sample` times a slow sample (0: none).
/// Accelerations in m/s^2 (the values below in g, 9.80665 m/s^2).
struct FastChannels {
  int per_sample = 0;  ///< must divide Run::substeps
  double ball_pass_per_rev = 9.3;
  double ball_pass_g = 0.025;  ///< at 100 rad/s, doubling every ball_pass_reference_N carried
  double ball_pass_reference_N = 6000;
  double excitation_g_per_sqrt_W = 0.008;
  double spall_impact_g = 0.5;  ///< an impact at Fault::spall_reference_N carried
  double mode_hz = 2600, mode_damping = 0.05;
  double gains[4] = {0.7, 0.5, 1.0, 1.4};  ///< x, y, z, nut: how much of the structure each sees
  double noise_g = 0.004;
  int pole_pairs = 5;
  double phase_noise_A = 0.04;
};

struct Run {
  Profile profile = Profile::kSine;
  Load load = Load::kSpring;
  double peak_load_N = 6000;
  double amplitude_m = 0.02;
  double frequency_hz = 0.4;
  double seconds = 20;
  double sample_rate_hz = 3000;
  int substeps = 16;
  double controller_rate_hz = 12000;
  std::uint64_t seed = 1;
};

struct Config {
  Plant plant;
  HiddenEffects hidden;
  Structure structure;
  Sensors sensors;
  Run run;
  Fault fault;
  FastChannels fast;
};

/// What a run leaves (or a chunk of it): channels sampled at run.sample_rate_hz, in SI, and the
/// fast ones at fast_rate_hz (empty without them).
struct Record {
  double sample_rate_hz = 0, fast_rate_hz = 0;
  long first_sample = 0;  ///< of a chunk: the run's index of its first slow sample
  std::vector<double> position_cmd_m, position_m, velocity_rad_s, current_A, load_N;
  std::vector<double> temp_motor_K, temp_nut_K;
  std::vector<double> accel_x, accel_y, accel_z, accel_nut;  ///< [m/s^2]
  std::vector<double> phase_a, phase_b, phase_c;             ///< [A]
  /// The plant's energy flows integrated over the run [J] (before any sensor): the balance
  /// electrical = mechanical + copper + screw + friction + kinetic change + cogging holds to the
  /// integrator's accuracy, and is a test.
  double electrical_J = 0, load_work_J = 0, copper_J = 0, screw_loss_J = 0, friction_J = 0;
  double kinetic_change_J = 0, cogging_J = 0, contact_J = 0;
  /// |electrical - everything it went to| / |electrical|: zero but for the integrator's error.
  double energy_imbalance() const;
};

Record simulate(const Config& config);

/// The same run handed over in chunks of about chunk_s seconds (each a Record of its samples,
/// first_sample set; the energy ledger on the last), so that a long run with fast channels is
/// never held whole. Same samples as simulate().
void simulate(const Config& config, double chunk_s, const std::function<void(Record&&)>& chunk);

/// Writes the record as a recording CSV of the documented contract (position in mm, temperatures
/// in degC, `# key: value` metadata first), creating or replacing `path`.
void write_csv(const Record& record, const std::string& path,
               const std::vector<std::pair<std::string, std::string>>& metadata);

}  // namespace foreign_stand
