#pragma once
// The sensor fault as the competing explanation of a misfit: the channel that carries the
// residual alone (as a slow step or ramp), a step or ramp of that sensor fitted to it, and
// whether the best candidate effect accounts for that channel instead. Internal to explain.
#include <optional>
#include <string>
#include <vector>

#include "workbench/explain.h"
#include "workbench/explain_context.h"
#include "workbench/refit_confirmation.h"

namespace emadiag::explain_steps {

// A sensor fault on `channel` as the competing explanation of its misfit: a step or a ramp of
// that sensor from an onset. The onset and kind are the best of 40 onsets by the first-order
// gain on fit `f` (at its optimum over its columns, so the fault's column needs only their span
// projected out: gain = 1/2 (a_perp . r)^2 / |a_perp|^2); then the sensor is corrected by the
// fitted fault and the group refitted, three times (a drifting RTD bends the thermal parameters
// far from where the fault's refit puts them, so the first-order gain alone was a third of it).
struct SensorFaultFit {
  double onset_s = 0;
  bool ramp = false;
  double gain = 0;  ///< cost drop against f's fit
};

// The channel with the most excess residual, and whether it carries the residual alone: most of
// the excess, mostly as 1 s means (a slow step or ramp), and large enough to be a fault of the
// sensor, at least half of one sample's noise (on 60 s of nominal sine-constant-low the base
// model's nut temperature drifts from the stand's by 16 mK RMS, a sixth of the thermocouple's
// 0.1 K, and was called a sensor fault).
struct LeadChannel {
  std::optional<ChannelExcess> lead;
  double total_excess = 0;
  bool alone = false;
};

/// The lead channel of x's fit, and whether it carries the residual alone.
LeadChannel lead_channel(const Context& x, const Comparison& comparison);

// Whether the best confirmed candidate accounts for the lead channel's step or ramp: when its
// own cost drop is more than half of that channel's excess; or when it is a mechanical effect
// and the model refitted with it (the thermal model held at its values) takes more than half of
// that excess away (the ramp is then the heat of a dissipation the speed rows see too, the nut
// warming under a hidden friction, not a lone sensor's); or when it is a thermal effect that
// removes most of what the model's own thermal parameters, refitted alike, leave of that
// channel's excess, and more than a step or ramp of that sensor would (sensor_fault_fit,
// refitted alike). A thermal effect's refit frees the thermal resistances, which can bend a
// thermometer's prediction to a broken sensor: through a warm-up whose load steps a drifting
// RTD is taken in part by the temperature coefficient (60 % of what the thermal refit leaves,
// in Explain.AWarmUpWithALoadStepShowsTheWindingTemperatureCoefficient), and the drift itself
// takes more.
struct LeadAccount {
  bool explains = false;
  bool thermal_structure = false;
  double left_with = INFINITY, left_without = INFINITY;  // of the lead channel's excess
  double effect_gain = 0;                                // cost the thermal effect takes of it
  SensorFaultFit fault;                                  // the competing sensor fault
};

/// Whether refit_of's effect accounts for the lead channel's step or ramp (above).
LeadAccount account_for_lead(const Context& x, const LeadChannel& l, const Screened& refit_of,
                             RefitsWithout& without);

}  // namespace emadiag::explain_steps
