#pragma once
// Residual generators of the observer bank, and what they exchange.
//
// The bank feeds data in hops of 0.5 s (the papers' feature hop); a residual's value is formed over
// a window of the last two hops (1 s). A generator turns the hop's samples into a per-sample
// residual signal r_k (at the 3 kHz rate) and accumulates, per hop, the sufficient statistics of
// its window value:
//   mean      the window mean of r                          (kinematic, tracking, current, thermal)
//   bias/gain the least-squares fit r = a + g phi over the window (torque: a = sensor offset,
//             g = relative efficiency change; phi = the predicted screw torque)
//   direct    a value the generator computes for the window itself (accelerometer energy ratios)
#include <array>
#include <cmath>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace emadiag {

/// One hop of samples, per channel (SI), at the slow (3 kHz) or fast (24 kHz) rate.
struct Hop {
  double start_time_s = 0.0;
  double slow_rate_hz = 3000.0, fast_rate_hz = 24000.0;
  std::map<std::string, std::span<const double>> slow, fast;
  std::span<const double> slow_channel(const std::string& name) const { return slow.at(name); }
  std::span<const double> fast_channel(const std::string& name) const { return fast.at(name); }
};

enum class WindowStatistic { kMean, kBias, kGain, kDirect };

/// Per-hop sums of a residual signal r (and a regressor phi for bias/gain).
struct HopSums {
  double n = 0, sum = 0, sum_sq = 0, peak = 0;
  double s_phi = 0, s_phi2 = 0, s_rphi = 0;
  double direct = NAN;
  void add(double r) {
    n += 1;
    sum += r;
    sum_sq += r * r;
    peak = std::max(peak, std::abs(r));
  }
  void add(double r, double phi) {
    add(r);
    s_phi += phi;
    s_phi2 += phi * phi;
    s_rphi += r * phi;
  }
  HopSums& operator+=(const HopSums& o) {
    n += o.n, sum += o.sum, sum_sq += o.sum_sq, peak = std::max(peak, o.peak);
    s_phi += o.s_phi, s_phi2 += o.s_phi2, s_rphi += o.s_rphi;
    direct = o.direct;  // the later hop's
    return *this;
  }
  /// The window value this statistic defines (NaN where undetermined, e.g. phi constant).
  double value(WindowStatistic s) const;
};

/// The sample-level description of a window (before normalization by the calibration).
struct WindowSample {
  double value = NAN;  ///< the statistic above
  double mean = NAN;   ///< mean of r
  double rms = NAN;    ///< RMS of r
  double peak = NAN;   ///< max |r|
};

/// What a residual needs of a recording, beyond its channels, to mean anything: the bank
/// disables it below min_rate_hz or, with needs_a_measured_speed, on a speed derived from the
/// rod; `emadiag model residuals` prints it.
struct ResidualNeeds {
  double min_rate_hz = 0;               ///< of the rate group holding its channels (0: any)
  std::string rate_reason;              ///< why that rate
  std::string excitation;               ///< what the recording must do for a fault to show in it
  bool needs_a_measured_speed = false;  ///< a speed derived from the position restates it
};

class ResidualGenerator {
 public:
  virtual ~ResidualGenerator() = default;
  /// The residuals it produces (one or two), and the statistic each one's window value is.
  virtual std::vector<std::string> names() const = 0;
  virtual std::vector<WindowStatistic> statistics() const = 0;
  /// Canonical channels it needs; the bank disables it, with a message, when one is absent.
  virtual std::vector<std::string> required_channels() const = 0;
  /// One line: what the residual compares.
  virtual std::string description() const = 0;
  virtual ResidualNeeds needs() const = 0;
  /// Per output, the smallest deviation of the window value that means anything physically (in
  /// its unit): a floor under the calibration's spread, so a residual that is nearly constant
  /// in the calibration segment does not alarm on rounding-level wander.
  virtual std::vector<double> resolution() const = 0;
  /// True when it learns a baseline of its own from the recording's first seconds (the
  /// accelerometers' vibration levels): against a reference (ObserverBankOptions::reference) there
  /// is no such segment, and the bank disables it, with a message.
  virtual bool learns_baseline_from_the_recording() const { return false; }
  /// Consumes one hop, adding to sums[k] for output k (sums are zeroed by the bank).
  virtual void consume(const Hop& hop, std::span<HopSums> sums) = 0;
};

}  // namespace emadiag
