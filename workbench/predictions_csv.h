#pragma once
// The model's predictions beside the measurements, as a CSV table (compare --predictions): what
// MATLAB's compare returns as its predicted output, for plotting and checking elsewhere.
//
// One row per residual row of the fit (ModelFit::rows), in the fit's order:
//   recording,channel,time_s,unit,measured,predicted
// recording counts from 1; channel is velocity, position (one step ahead from the measured state)
// or temp_motor, temp_nut (0.1 s block means simulated from the fitted initial temperatures);
// time_s the row's time [s]; unit the SI unit (rad_s, m, K); values in shortest round-trip form.
#include <string>

#include "estimation/model_fit.h"

namespace emadiag {

std::string predictions_csv(const ModelFit& fit);

}  // namespace emadiag
