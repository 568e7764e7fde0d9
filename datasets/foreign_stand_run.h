#pragma once
// The catalog's scenarios run on the foreign stand (datasets/foreign_stand), so that a study can
// take its data from a stand whose structure is not the base model's (doc/study.md).
//
// A scenario's condition becomes the stand's profile and load at the condition's peak load (the
// stand keeps its own stroke, +-20 mm at 0.4 Hz, and its own actuator); its component fault
// (ball_jam, spall) becomes the stand's own jammed return or spalled raceway from the onset; a
// sensor fault is injected on the stand's outputs by SensorFaultSink, as on the test stand. The
// channels are the test stand's (test_stand_layouts): seven at 3 kHz, four accelerometers and
// three phase currents at 24 kHz.
#include <cstdint>
#include <string>
#include <vector>

#include "datasets/scenarios.h"
#include "lib/io/recording_sink.h"
#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag {

/// The foreign stand's structural variations by name, "reference" first.
std::vector<std::string> foreign_stand_variations();

/// Streams scenario `s` on the stand's variation to `sink`, seeded from `seed` and the run's
/// name (a sensor fault's run is the nominal run with the fault on its outputs). `effects` are
/// hidden in the stand's truth, each the family's hidden effect of that catalog name
/// (foreign_stand_effects). InputError when the variation or an effect is unknown, naming those
/// there are.
void simulate_foreign_scenario(const std::string& variation, const Scenario& s, std::uint64_t seed,
                               RecordingSink& sink, const std::vector<std::string>& effects = {});
/// The same run held whole (short runs: the identification's).
Recording foreign_scenario_recording(const std::string& variation, const Scenario& s,
                                     std::uint64_t seed,
                                     const std::vector<std::string>& effects = {});

/// The catalog effects the foreign stand can hide, by the catalog's names.
std::vector<std::string> foreign_stand_effects();

/// What the datasheet of the foreign stand's actuator tells its user: the base model with the
/// stand's nominal screw lead, winding resistance, thermal values and ambient temperature, and
/// the rest at the base model's defaults (to be identified). Its reference plant's values, for
/// every variation: a datasheet does not know that a rig's parameters drifted 30 %.
EmaModel foreign_stand_datasheet();

}  // namespace emadiag
