#include "datasets/sensor_faults.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string_view>
#include <utility>

#include "lib/channels.h"
#include "lib/error.h"
#include "lib/parse_number.h"
#include "lib/split_text.h"
#include "lib/units.h"

namespace emadiag {

std::string_view sensor_fault_kind_name(SensorFaultKind kind) {
  switch (kind) {
    case SensorFaultKind::kBias:
      return "bias";
    case SensorFaultKind::kDrift:
      return "drift";
    case SensorFaultKind::kScaling:
      return "scaling";
    case SensorFaultKind::kNoise:
      return "noise";
    case SensorFaultKind::kLossOfSignal:
      return "loss_of_signal";
    case SensorFaultKind::kStuck:
      return "stuck";
    case SensorFaultKind::kDropout:
      return "dropout";
  }
  return "?";
}

SensorFaultInjector::SensorFaultInjector(SensorFaultSpec spec, double sample_rate_hz,
                                         double run_end_s, Rng rng)
    : spec_(std::move(spec)), rate_(sample_rate_hz), rng_(rng), amount_(spec_.amount) {
  EMADIAG_CHECK(sample_rate_hz > 0.0, "sample rate");
  EMADIAG_CHECK(spec_.snr > 0.0, "SNR must be positive");
  const double end = std::min(spec_.end_s, run_end_s);
  onset_index_ = static_cast<std::size_t>(std::ceil(spec_.onset_s * rate_ - 1e-9));
  end_index_ = static_cast<std::size_t>(std::ceil(end * rate_ - 1e-9));
  resolved_ = !spec_.amount_is_fraction_of_peak_to_peak;
  if (spec_.kind != SensorFaultKind::kDropout || end_index_ <= onset_index_) return;

  // Dropouts: K drops whose spans add to f of the window, placed without overlap. The window is cut
  // into K equal slots; each drop sits at a random offset inside its slot.
  EMADIAG_CHECK(spec_.min_drops >= 1 && spec_.min_drops <= spec_.max_drops, "dropout count range");
  const long drops = rng_.uniform_int(spec_.min_drops, spec_.max_drops);
  const double fraction = rng_.uniform(spec_.min_span, spec_.max_span);
  const double window = static_cast<double>(end_index_ - onset_index_);
  const double slot = window / static_cast<double>(drops);
  const double drop_len = fraction * window / static_cast<double>(drops);
  for (long k = 0; k < drops; ++k) {
    const double start =
        static_cast<double>(onset_index_) + k * slot + rng_.uniform() * (slot - drop_len);
    const auto b = static_cast<std::size_t>(std::llround(start));
    dropouts_.emplace_back(b, b + static_cast<std::size_t>(std::llround(drop_len)));
  }
}

double SensorFaultInjector::fault_value(double x, std::size_t index) {
  switch (spec_.kind) {
    case SensorFaultKind::kBias:
      return x + amount_ * (1.0 + rng_.normal() / spec_.snr);
    case SensorFaultKind::kDrift: {
      if (segment_left_ == 0) {
        segment_left_ = static_cast<std::size_t>(
            rng_.uniform_int(1, static_cast<long>(spec_.max_segment_samples)));
        drift_rate_ = amount_ * (1.0 + rng_.normal() / spec_.snr);
      }
      --segment_left_;
      drift_offset_ += drift_rate_ / rate_;
      return x + drift_offset_;
    }
    case SensorFaultKind::kScaling:
      return amount_ * (1.0 + rng_.normal() / spec_.snr) * x;
    case SensorFaultKind::kNoise:
      return x + amount_ * rng_.normal();
    case SensorFaultKind::kLossOfSignal:
      return amount_ > 0.0 ? amount_ * rng_.normal() : 0.0;
    case SensorFaultKind::kStuck:
      if (!stuck_set_) {
        stuck_ = std::isnan(spec_.stuck_value) ? x : spec_.stuck_value;
        stuck_set_ = true;
      }
      return stuck_ + (amount_ > 0.0 ? amount_ * rng_.normal() : 0.0);
    case SensorFaultKind::kDropout:
      while (next_drop_ < dropouts_.size() && index >= dropouts_[next_drop_].second) ++next_drop_;
      if (next_drop_ < dropouts_.size() && index >= dropouts_[next_drop_].first) return 0.0;
      return x;
  }
  return x;
}

void SensorFaultInjector::apply(std::span<double> samples, std::size_t first_index) {
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::size_t index = first_index + k;
    if (index < onset_index_) {
      pre_min_ = std::min(pre_min_, samples[k]);
      pre_max_ = std::max(pre_max_, samples[k]);
      continue;
    }
    if (index >= end_index_) continue;
    if (!resolved_ && spec_.kind == SensorFaultKind::kBias) {
      amount_ = spec_.amount * (std::isfinite(pre_max_) ? pre_max_ - pre_min_ : 0.0);
      resolved_ = true;
    }
    samples[k] = fault_value(samples[k], index);
  }
}

bool is_paper_sensor_fault(const std::string& fault) {
  return fault == "tc_drift" || fault == "tc_bias" || fault == "accel_z_scaling" ||
         fault == "accel_x_dead";
}

SensorFaultSpec paper_sensor_fault(const std::string& fault, double onset_s) {
  SensorFaultSpec s;
  s.onset_s = onset_s;
  if (fault == "tc_drift") {
    s.kind = SensorFaultKind::kDrift;
    s.channel = "temp_nut";
    s.amount = 0.02 * kKelvinPerFahrenheitDegree;  // 0.02 degF/s
  } else if (fault == "tc_bias") {
    s.kind = SensorFaultKind::kBias;
    s.channel = "temp_nut";
    s.amount = 1.0;  // 100 % of the pre-onset peak-to-peak
    s.amount_is_fraction_of_peak_to_peak = true;
  } else if (fault == "accel_z_scaling") {
    s.kind = SensorFaultKind::kScaling;
    s.channel = "accel_z";
    s.amount = 1.5;
  } else if (fault == "accel_x_dead") {
    s.kind = SensorFaultKind::kLossOfSignal;
    s.channel = "accel_x";
    s.amount = 0.0;
  } else {
    throw InputError(fmt::format(
        "unknown sensor fault '{}'; the papers' cases are tc_drift, tc_bias, accel_z_scaling, "
        "accel_x_dead",
        fault));
  }
  return s;
}

namespace {

std::optional<SensorFaultKind> sensor_fault_kind(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, SensorFaultKind>, 7> kKinds{{
      {"bias", SensorFaultKind::kBias},
      {"drift", SensorFaultKind::kDrift},
      {"scaling", SensorFaultKind::kScaling},
      {"noise", SensorFaultKind::kNoise},
      {"dead", SensorFaultKind::kLossOfSignal},
      {"stuck", SensorFaultKind::kStuck},
      {"dropout", SensorFaultKind::kDropout},
  }};
  for (const auto& [n, kind] : kKinds)
    if (n == name) return kind;
  return std::nullopt;
}

}  // namespace

SensorFaultSpec parse_sensor_fault(const std::string& text, double onset_s) {
  std::vector<std::string_view> parts;
  split_text(text, ':', parts);
  const auto fail = [&](const std::string& what) -> SensorFaultSpec {
    throw InputError(
        fmt::format("sensor fault '{}': {} (expected KIND:CHANNEL[:AMOUNT[:UNIT]], "
                    "KIND one of bias, drift, scaling, noise, dead, stuck, dropout)",
                    text, what));
  };
  if (parts.size() < 2 || parts.size() > 4) return fail("wrong number of ':'-separated parts");
  SensorFaultSpec s;
  s.onset_s = onset_s;
  s.channel = std::string(parts[1]);
  const auto spec = find_canonical_channel(s.channel);
  if (!spec) return fail(fmt::format("unknown channel '{}'", s.channel));
  const std::optional<SensorFaultKind> kind = sensor_fault_kind(parts[0]);
  if (!kind) return fail(fmt::format("unknown kind '{}'", parts[0]));
  s.kind = *kind;
  const bool needs_amount = s.kind == SensorFaultKind::kBias || s.kind == SensorFaultKind::kDrift ||
                            s.kind == SensorFaultKind::kScaling ||
                            s.kind == SensorFaultKind::kNoise;
  if (parts.size() < 3) {
    if (needs_amount) return fail("this kind needs an amount");
    return s;
  }
  const std::optional<double> parsed = parse_whole_number(parts[2]);
  if (!parsed || !std::isfinite(*parsed))
    return fail(fmt::format("amount '{}' is not a number", parts[2]));
  s.amount = *parsed;
  if (parts.size() < 4) return s;
  std::string unit(parts[3]);
  if (unit == "%pp") {
    if (s.kind != SensorFaultKind::kBias) return fail("%pp applies to a bias only");
    s.amount = *parsed / 100.0;
    s.amount_is_fraction_of_peak_to_peak = true;
    return s;
  }
  const bool per_second = unit.size() > 2 && unit.substr(unit.size() - 2) == "/s";
  if (s.kind == SensorFaultKind::kDrift && !per_second)
    return fail(fmt::format("a drift rate takes a unit per second, e.g. {}/s", unit));
  if (per_second) unit.resize(unit.size() - 2);
  const auto u = find_unit(unit);
  if (!u || u->dimension != spec->dimension)
    return fail(fmt::format("unit '{}' does not fit {}; allowed: {}", parts[3], s.channel,
                            allowed_suffixes(spec->dimension)));
  if (s.kind == SensorFaultKind::kScaling) return fail("a scale factor takes no unit");
  s.amount = *parsed * u->scale;  // a difference: offsets cancel
  return s;
}

namespace {
constexpr std::array kRanges{
    LiteratureRange{SensorFaultKind::kBias, 0.012, 0.20, 0.60, "fraction of the nominal value"},
    LiteratureRange{SensorFaultKind::kScaling, 0.3, 0.45, 0.7, "scale factor (attenuating)"},
    LiteratureRange{SensorFaultKind::kScaling, 2.5, 3.28, 4.8, "scale factor (amplifying)"},
    LiteratureRange{SensorFaultKind::kDrift, 0.06, 0.29, 0.75,
                    "fraction of the nominal value reached at the end of the drift"},
    LiteratureRange{SensorFaultKind::kNoise, 0.025, 0.20, 2.50,
                    "noise sigma, fraction of peak-to-peak"},
    LiteratureRange{SensorFaultKind::kDropout, 2, 8, 10,
                    "drops over 20-29 % (median 23 %) of the data"},
};
}  // namespace

std::span<const LiteratureRange> literature_ranges() {
  return kRanges;
}

SensorFaultSpec literature_preset(SensorFaultKind kind, const std::string& level,
                                  const std::string& channel, double nominal_value,
                                  double peak_to_peak, double onset_s, double end_s) {
  const LiteratureRange* range = nullptr;
  for (const LiteratureRange& r : kRanges)
    if (r.kind == kind) {
      range = &r;
      break;
    }
  if (!range)
    throw InputError(
        fmt::format("Table 1 gives no range for the fault '{}' (it has: bias, "
                    "scaling, drift, noise, dropout)",
                    sensor_fault_kind_name(kind)));
  double v;
  if (level == "min")
    v = range->min;
  else if (level == "median")
    v = range->median;
  else if (level == "max")
    v = range->max;
  else
    throw InputError(fmt::format("preset level '{}': expected min, median or max", level));
  SensorFaultSpec s;
  s.kind = kind;
  s.channel = channel;
  s.onset_s = onset_s;
  s.end_s = end_s;
  switch (kind) {
    case SensorFaultKind::kBias:
      s.amount = v * nominal_value;
      break;
    case SensorFaultKind::kScaling:
      s.amount = v;
      break;
    case SensorFaultKind::kDrift:
      s.amount = v * nominal_value / (end_s - onset_s);
      break;
    case SensorFaultKind::kNoise:
      s.amount = v * peak_to_peak;
      break;
    case SensorFaultKind::kDropout:
      s.min_drops = s.max_drops = static_cast<int>(v);
      if (level == "median") s.min_span = s.max_span = 0.23;
      break;
    default:
      break;
  }
  return s;
}

}  // namespace emadiag
