#include "classifier/paper_features.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "lib/error.h"

namespace emadiag {
namespace {

enum Role { kTempNut, kTempMotor, kAccelX, kAccelY, kAccelZ, kPosition, kLoad, kRoles };
constexpr const char* kRoleChannel[kRoles] = {"temp_nut", "temp_motor", "accel_x", "accel_y",
                                              "accel_z",  "position",   "load"};

/// Sums of y and of (t, y) for mean, variance and the least-squares slope, t in seconds from the
/// start of the sums' first hop.
struct Moments {
  double n = 0, sy = 0, syy = 0, st = 0, stt = 0, sty = 0;
  /// This (earlier) hop followed by `later`, whose times start `offset_s` after this one's.
  Moments then(const Moments& later, double offset_s) const {
    Moments m = *this;
    const double o = offset_s;
    m.n += later.n, m.sy += later.sy, m.syy += later.syy;
    m.st += later.st + o * later.n;
    m.stt += later.stt + 2 * o * later.st + o * o * later.n;
    m.sty += later.sty + o * later.sy;
    return m;
  }
  double mean() const { return sy / n; }
  double sd() const { return std::sqrt(std::max(0.0, (syy - sy * sy / n) / std::max(1.0, n - 1))); }
  double slope() const {
    const double sxx = stt - st * st / n;
    return sxx > 0 ? (sty - st * sy / n) / sxx : 0.0;
  }
};

/// LPI and FI sums of a hop.
struct MotionSums {
  double segments = 0, s_abs = 0, s_sq = 0;                 // sub-segment slopes
  double peak = -1, d_at_peak = 0;                          // peak |F| and |x - x_0| there
  double n = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;  // a = |F|, b = |x - x_0|
  MotionSums then(const MotionSums& o) const {
    MotionSums m = *this;
    m.segments += o.segments, m.s_abs += o.s_abs, m.s_sq += o.s_sq;
    if (o.peak > m.peak) m.peak = o.peak, m.d_at_peak = o.d_at_peak;
    m.n += o.n, m.sa += o.sa, m.sb += o.sb, m.saa += o.saa, m.sbb += o.sbb, m.sab += o.sab;
    return m;
  }
};

}  // namespace

namespace {
// The accelerations' sums in four lanes, sample j of the hop in lane j mod 4 (what the rows'
// chunking cannot change), so that the 24 kHz sums vectorize; finish_hop adds the lanes.
struct Lanes {
  std::array<double, 4> sy{}, syy{};
  double total_sy() const { return (sy[0] + sy[1]) + (sy[2] + sy[3]); }
  double total_syy() const { return (syy[0] + syy[1]) + (syy[2] + syy[3]); }
};
}  // namespace

struct PaperFeatureExtractor::Hop {
  std::array<Moments, kRoles> moments;  // the sums each role's statistics use
  Moments time;                         // n, st, stt while the hop is in progress
  std::array<Lanes, kRoles> lanes;      // the accelerations' sums while it is in progress
  MotionSums motion;
  double duration_s = 0;
  int parts = 0;  // groups that have contributed
};

struct PaperFeatureExtractor::Group {
  double rate = 0;
  std::size_t hop_samples = 0, in_hop = 0, hops_done = 0;
  std::array<int, kRoles> column;  // -1 when the role is not in this group
  Hop current;
  // LPI sub-segment in progress (position samples)
  std::size_t segment_samples = 0;
  std::vector<double> segment;
};

PaperFeatureExtractor::PaperFeatureExtractor(PaperFeatureOptions options) : options_(options) {}
PaperFeatureExtractor::~PaperFeatureExtractor() = default;

void PaperFeatureExtractor::begin(const Metadata&, const std::vector<RateGroupLayout>& groups) {
  groups_.assign(groups.size(), Group{});
  hops_.clear();
  windows_.clear();
  std::array<int, kRoles> where;
  where.fill(-1);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    Group& G = groups_[g];
    G.column.fill(-1);
    G.rate = groups[g].sample_rate_hz;
    G.hop_samples = static_cast<std::size_t>(std::llround(options_.hop_s * G.rate));
    G.segment_samples = std::max<std::size_t>(
        2, static_cast<std::size_t>(std::llround(options_.lpi_segment_s * G.rate)));
    for (int r = 0; r < kRoles; ++r)
      for (std::size_t k = 0; k < groups[g].names.size(); ++k)
        if (groups[g].names[k] == kRoleChannel[r]) G.column[r] = static_cast<int>(k), where[r] = g;
  }
  for (int r = 0; r < kRoles; ++r)
    if (where[r] < 0)
      throw InputError(
          fmt::format("the papers' features need channel '{}', which the recording "
                      "does not have",
                      kRoleChannel[r]));
  if (where[kPosition] != where[kLoad])
    throw InputError("the force indicator needs 'position' and 'load' at the same sample rate");
}

namespace {

// The running sums of one role over the samples [i, i + n) of its column, the sample times
// t0 + k h (seconds from the hop's start): y's sums for the temperatures' mean and slope, y and
// y^2 for the accelerations' deviation (in lanes). Each sum runs over the samples in an order
// the rows' chunking cannot change, so that the features do not depend on how the rows arrive.
void add_temperature(const double* y, std::size_t n, std::size_t first, double h, Moments& m) {
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(first + k) * h;
    m.sy += y[k], m.sty += t * y[k];
  }
}
void add_vibration(const double* y, std::size_t n, std::size_t first, Lanes& l) {
  std::size_t k = 0;
  const auto one = [&](std::size_t at) {
    const std::size_t j = (first + at) & 3;
    l.sy[j] += y[at], l.syy[j] += y[at] * y[at];
  };
  for (; k < n && ((first + k) & 3) != 0; ++k) one(k);
  for (; k + 4 <= n; k += 4)
    for (std::size_t j = 0; j < 4; ++j) l.sy[j] += y[k + j], l.syy[j] += y[k + j] * y[k + j];
  for (; k < n; ++k) one(k);
}

}  // namespace

void PaperFeatureExtractor::write(std::size_t g, const std::vector<std::span<const double>>& c) {
  Group& G = groups_.at(g);
  const std::size_t rows = c.empty() ? 0 : c.front().size();
  const double h = 1.0 / G.rate;
  for (std::size_t i = 0; i < rows;) {
    const std::size_t n = std::min(rows - i, G.hop_samples - G.in_hop);  // up to the hop's end
    add_samples(G, c, i, n, h);
    i += n;
    G.in_hop += n;
    if (G.in_hop == G.hop_samples) finish_hop(G, h);
  }
  close_hops();
}

void PaperFeatureExtractor::add_samples(Group& G, const std::vector<std::span<const double>>& c,
                                        std::size_t i, std::size_t n, double h) {
  Moments& time = G.current.time;  // the sample times' sums, the same for every role
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(G.in_hop + k) * h;
    time.n += 1, time.st += t, time.stt += t * t;
  }
  const auto column = [&](int r) { return c[static_cast<std::size_t>(G.column[r])].data() + i; };
  for (int r : {kTempNut, kTempMotor})
    if (G.column[r] >= 0) add_temperature(column(r), n, G.in_hop, h, G.current.moments[r]);
  for (int r : {kAccelX, kAccelY, kAccelZ})
    if (G.column[r] >= 0) add_vibration(column(r), n, G.in_hop, G.current.lanes[r]);
  if (G.column[kPosition] >= 0) add_motion(G, column(kPosition), column(kLoad), n);
}

void PaperFeatureExtractor::add_motion(Group& G, const double* x, const double* f, std::size_t n) {
  const double x0 = options_.neutral_position_m;
  MotionSums& m = G.current.motion;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = std::abs(f[k]);
    const double b = std::abs(x[k] - x0);
    if (a > m.peak) m.peak = a, m.d_at_peak = b;
    m.n += 1, m.sa += a, m.sb += b, m.saa += a * a, m.sbb += b * b, m.sab += a * b;
    G.segment.push_back(x[k]);
    if (G.segment.size() == G.segment_samples) {
      // least-squares slope over the sub-segment, samples at j = 0..m-1
      const double mm = static_cast<double>(G.segment_samples), jbar = 0.5 * (mm - 1);
      double num = 0;
      for (std::size_t j = 0; j < G.segment.size(); ++j)
        num += (static_cast<double>(j) - jbar) * G.segment[j];
      const double s = num / (mm * (mm * mm - 1) / 12.0) * G.rate;
      m.segments += 1, m.s_abs += std::abs(s), m.s_sq += s * s;
      G.segment.clear();
    }
  }
}

void PaperFeatureExtractor::finish_hop(Group& G, double h) {
  G.current.duration_s = static_cast<double>(G.hop_samples) * h;
  if (hops_.size() <= G.hops_done) hops_.resize(G.hops_done + 1);
  Hop& H = hops_[G.hops_done];
  for (int r = 0; r < kRoles; ++r)
    if (G.column[r] >= 0) {
      H.moments[r] = G.current.moments[r];
      if (r == kAccelX || r == kAccelY || r == kAccelZ)
        H.moments[r].sy = G.current.lanes[r].total_sy(),
        H.moments[r].syy = G.current.lanes[r].total_syy();
      H.moments[r].n = G.current.time.n;
      H.moments[r].st = G.current.time.st;
      H.moments[r].stt = G.current.time.stt;
    }
  if (G.column[kPosition] >= 0) H.motion = G.current.motion;
  H.duration_s = G.current.duration_s;
  ++H.parts;
  G.current = Hop{};
  G.segment.clear();  // sub-segments do not straddle hops (0.5 s / 0.002 s = 250 exactly)
  G.in_hop = 0;
  ++G.hops_done;
}

void PaperFeatureExtractor::close_hops() {
  const int needed = static_cast<int>(groups_.size());
  // windows_[w] pairs hops w and w + 1
  while (windows_.size() + 1 < hops_.size() && hops_[windows_.size()].parts == needed &&
         hops_[windows_.size() + 1].parts == needed) {
    const std::size_t w = windows_.size();
    const Hop& a = hops_[w];
    const Hop& b = hops_[w + 1];
    std::array<Moments, kRoles> m;
    for (int r = 0; r < kRoles; ++r) m[r] = a.moments[r].then(b.moments[r], a.duration_s);
    const MotionSums ms = a.motion.then(b.motion);
    PaperWindowStatistics s;
    s.end_s = options_.hop_s * static_cast<double>(w + 2);
    s.temp_nut_mean = m[kTempNut].mean();
    s.temp_motor_mean = m[kTempMotor].mean();
    s.temp_nut_slope = m[kTempNut].slope();
    s.temp_motor_slope = m[kTempMotor].slope();
    s.sd_x = m[kAccelX].sd();
    s.sd_y = m[kAccelY].sd();
    s.sd_z = m[kAccelZ].sd();
    if (ms.segments > 1) {
      const double mean_abs = ms.s_abs / ms.segments;
      s.lpi = std::max(0.0, ms.s_sq / ms.segments - mean_abs * mean_abs);
    }
    const double va = ms.saa - ms.sa * ms.sa / ms.n, vb = ms.sbb - ms.sb * ms.sb / ms.n;
    const double corr = va > 0 && vb > 0 ? (ms.sab - ms.sa * ms.sb / ms.n) / std::sqrt(va * vb) : 0;
    const bool spring = corr > options_.spring_correlation && ms.d_at_peak > 0;
    s.fi = spring ? ms.peak / ms.d_at_peak * (ms.sb / ms.n) : std::max(0.0, ms.peak);
    windows_.push_back(s);
  }
}

PaperFeatureReference PaperFeatureReference::fit(const std::vector<PaperWindowStatistics>& nominal,
                                                 double slope_quantile) {
  if (nominal.empty())
    throw InputError(
        "the nominal temperature range needs nominal training windows; there are none");
  EMADIAG_CHECK(slope_quantile > 0 && slope_quantile <= 1, "slope quantile in (0, 1]");
  PaperFeatureReference r;
  r.nut_lo = r.motor_lo = INFINITY;
  r.nut_hi = r.motor_hi = -INFINITY;
  std::vector<double> nut, motor;
  for (const auto& w : nominal) {
    r.nut_lo = std::min(r.nut_lo, w.temp_nut_mean), r.nut_hi = std::max(r.nut_hi, w.temp_nut_mean);
    r.motor_lo = std::min(r.motor_lo, w.temp_motor_mean);
    r.motor_hi = std::max(r.motor_hi, w.temp_motor_mean);
    nut.push_back(std::abs(w.temp_nut_slope));
    motor.push_back(std::abs(w.temp_motor_slope));
  }
  const auto quantile = [&](std::vector<double>& v) {
    const auto k = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(v.size() - 1),
                         std::ceil(slope_quantile * static_cast<double>(v.size())) - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
  };
  r.nut_slope = quantile(nut);
  r.motor_slope = quantile(motor);
  return r;
}

std::array<double, kPaperFeatureCount> paper_features(const PaperWindowStatistics& w,
                                                      const PaperFeatureReference& ref) {
  const auto outside = [](double v, double lo, double hi) {
    return std::max({0.0, v - hi, lo - v});
  };
  return {outside(w.temp_nut_mean, ref.nut_lo, ref.nut_hi),
          outside(w.temp_motor_mean, ref.motor_lo, ref.motor_hi),
          w.sd_x,
          w.sd_y,
          w.sd_z,
          std::abs(w.temp_motor_slope) > ref.motor_slope ? 1.0 : 0.0,
          std::abs(w.temp_nut_slope) > ref.nut_slope ? 1.0 : 0.0,
          w.lpi,
          w.fi};
}

}  // namespace emadiag
