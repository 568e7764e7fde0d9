#pragma once
// What a recording's excitation lets the one-step fit resolve, counted in samples: how long the
// speed stays inside a low-speed band at each pass through it, and how long the load takes to
// reverse. explain calls an effect "cannot show" from these (doc/decisions.md §46, §47): a shape
// needs a few samples to be resolved.
#include <optional>
#include <string>
#include <vector>

#include "lib/recording.h"

namespace emadiag {

/// The median number of speed samples at |omega| < band [rad/s] per pass through that band (0
/// when the speed never enters it), over the recordings' velocity channels. A pass ends when
/// |omega| exceeds 2 band, so that the noise at the band's edge does not split one. At 3 kHz a
/// triangle profile's 62 rad/s ramps cross 20 rad/s in 2 samples; a 0.5 Hz sine of 97 rad/s peak
/// stays under it for about 400.
double median_slow_pass_samples(const std::vector<Recording>& recordings, double band);

/// The median number of samples per reversal of the load, over the recordings' load channels:
/// the samples between the last at one sign with |F| at 0.9 of its median or more and the first
/// such at the other sign. 0 when the load never reverses; +infinity when no recording has a load
/// above ten times its noise (then the load cannot make an effect look like another). A constant
/// load reversing with a triangle's speed jumps from -F0 to +F0 between two samples at 900 lbf
/// and takes 8 samples at 1800 lbf (3 kHz); with a 0.5 Hz sine's, 97 (3 kHz) and 32 (1 kHz).
double median_load_reversal_samples(const std::vector<Recording>& recordings);

/// The load of a recording whose load channel never changes (a constant from a column mapping or
/// a `# load_N:` metadata line: no load cell), or nothing.
std::optional<double> constant_load_N(const Recording& recording);

/// The share of the moving speed samples (|omega| > 1 rad/s) at which a torque periodic in the
/// rotor angle, `periods_per_rev` periods a revolution, has at least `samples_per_period` samples
/// in one period: rate / (periods_per_rev |omega| / 2 pi) >= samples_per_period. 1 when no
/// recording moves. Together the fastest frequency met, periods_per_rev max|omega| / 2 pi [Hz].
struct AnglePeriodResolution {
  double share = 1.0;
  double fastest_hz = 0.0;
  double sample_rate_hz = 0.0;
};
AnglePeriodResolution resolved_angle_period_share(const std::vector<Recording>& recordings,
                                                  double periods_per_rev,
                                                  double samples_per_period);

}  // namespace emadiag
