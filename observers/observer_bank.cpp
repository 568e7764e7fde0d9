#include "observers/observer_bank.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "lib/error.h"
#include "lib/io/recording_csv.h"
#include "lib/io/recording_mat.h"
#include "lib/numerics/chi_square.h"
#include "observers/redundant_sensors.h"

namespace emadiag {

// Per residual: its statistic, the hop sums of the last hop, raw window values, calibration and
// the evaluation's state.
struct ObserverBank::Output {
  std::string name;
  WindowStatistic statistic;
  HopSums previous;
  bool have_previous = false;
  std::vector<WindowSample> raw;  // per window
  double mu = 0, sigma = 1, rms0 = 1;
  bool unreferenced = false;  // against a reference that has no baseline for it
  double s_plus = 0, s_minus = 0;
  int exceed = 0;
  double first_alarm = NAN;
};

ObserverBank::ObserverBank(const EmaModel& model, ObserverBankOptions options)
    : model_(model), options_(options) {}

ObserverBank::~ObserverBank() = default;

void ObserverBank::begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) {
  layouts_ = groups;
  result_ = ObserverBankResult();
  chi_square_threshold_ = chi_square_quantile(1.0 - options_.false_alarm_rate, 1.0);
  alarms_from_s_ =
      options_.reference.empty() ? options_.residuals.calibration_s : options_.settle_s;
  result_.calibration_end_s = alarms_from_s_;
  assign_rate_groups(groups);
  enable_generators(groups, metadata);
}

void ObserverBank::assign_rate_groups(const std::vector<RateGroupLayout>& groups) {
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& n = groups[g].names;
    const bool has_fast =
        std::count(n.begin(), n.end(), "accel_x") || std::count(n.begin(), n.end(), "phase_a");
    if (has_fast && fast_ < 0)
      fast_ = static_cast<int>(g);
    else if (slow_ < 0)
      slow_ = static_cast<int>(g);
  }
  if (slow_ < 0)
    throw InputError("the observer bank needs a 3 kHz-class rate group (position, current, ...)");
  for (int k : {slow_, fast_}) {
    if (k < 0) continue;
    const std::size_t slot = k == slow_ ? 0 : 1;
    buffer_[slot].assign(groups[static_cast<std::size_t>(k)].names.size(), {});
    hop_size_[slot] = static_cast<std::size_t>(
        std::llround(options_.hop_s * groups[static_cast<std::size_t>(k)].sample_rate_hz));
  }
  if (fast_ >= 0 && hop_size_[1] % std::max<std::size_t>(1, hop_size_[0]) != 0)
    throw InputError(
        fmt::format("the fast rate ({} Hz) must be a whole multiple of the slow rate ({} Hz)",
                    groups[static_cast<std::size_t>(fast_)].sample_rate_hz,
                    groups[static_cast<std::size_t>(slow_)].sample_rate_hz));
}

namespace {

// Why the bank cannot run `gen` on a recording of these groups and metadata (empty: it can).
std::string why_disabled(const ResidualGenerator& gen, const std::vector<RateGroupLayout>& groups,
                         const Metadata& metadata, bool against_a_reference) {
  if (against_a_reference && gen.learns_baseline_from_the_recording())
    return "its baseline is learnt from the recording's own first seconds, which a reference "
           "replaces";
  std::string missing;
  double rate = INFINITY;  // the slowest group holding one of its channels
  for (const std::string& c : gen.required_channels()) {
    const auto g = std::find_if(groups.begin(), groups.end(), [&](const RateGroupLayout& l) {
      return std::count(l.names.begin(), l.names.end(), c) > 0;
    });
    if (g == groups.end())
      missing += (missing.empty() ? "" : ", ") + c;
    else
      rate = std::min(rate, g->sample_rate_hz);
  }
  if (!missing.empty()) return fmt::format("channel(s) {} absent from the recording", missing);
  const ResidualNeeds needs = gen.needs();
  if (rate < needs.min_rate_hz)
    return fmt::format("its channels are at {:g} Hz, and it needs {:g} Hz or faster: {}", rate,
                       needs.min_rate_hz, needs.rate_reason);
  if (const std::string* from = metadata.find("velocity_derived_from");
      from && needs.needs_a_measured_speed)
    return fmt::format("the speed was derived from the rod ({}), so it restates the position",
                       *from);
  return "";
}

}  // namespace

void ObserverBank::enable_generators(const std::vector<RateGroupLayout>& groups,
                                     const Metadata& metadata) {
  generators_ = make_ema_residual_generators(model_, options_.residuals);
  outputs_.clear();
  resolution_.clear();
  enabled_.clear();
  first_output_.clear();
  for (auto& gen : generators_) {
    const auto names = gen->names();
    if (const std::string why = why_disabled(*gen, groups, metadata, !options_.reference.empty());
        !why.empty()) {
      result_.disabled.push_back(fmt::format("{} disabled: {}", fmt::join(names, ", "), why));
      continue;
    }
    enabled_.push_back(gen.get());
    first_output_.push_back(outputs_.size());
    const auto stats = gen->statistics();
    const auto floors = gen->resolution();
    resolution_.insert(resolution_.end(), floors.begin(), floors.end());
    for (std::size_t k = 0; k < names.size(); ++k) {
      Output o;
      o.name = names[k];
      o.statistic = stats[k];
      outputs_.push_back(std::move(o));
      result_.residuals.push_back(names[k]);
      result_.descriptions.push_back(gen->description());
    }
  }
}

void ObserverBank::write(std::size_t g, const std::vector<std::span<const double>>& columns) {
  const int gi = static_cast<int>(g);
  if (gi != slow_ && gi != fast_) return;
  auto& buf = buffer_[gi == slow_ ? 0 : 1];
  for (std::size_t k = 0; k < columns.size(); ++k)
    buf[k].insert(buf[k].end(), columns[k].begin(), columns[k].end());
  for (;;) {
    const bool slow_ready = !buffer_[0].empty() && buffer_[0][0].size() >= hop_size_[0];
    const bool fast_ready =
        fast_ < 0 || (!buffer_[1].empty() && buffer_[1][0].size() >= hop_size_[1]);
    if (!slow_ready || !fast_ready) return;
    process_hop();
  }
}

void ObserverBank::process_hop() {
  Hop hop;
  hop.start_time_s = hop_start_s_;
  hop.slow_rate_hz = layouts_[static_cast<std::size_t>(slow_)].sample_rate_hz;
  for (std::size_t k = 0; k < buffer_[0].size(); ++k)
    hop.slow[layouts_[static_cast<std::size_t>(slow_)].names[k]] =
        std::span<const double>(buffer_[0][k].data(), hop_size_[0]);
  if (fast_ >= 0) {
    hop.fast_rate_hz = layouts_[static_cast<std::size_t>(fast_)].sample_rate_hz;
    for (std::size_t k = 0; k < buffer_[1].size(); ++k)
      hop.fast[layouts_[static_cast<std::size_t>(fast_)].names[k]] =
          std::span<const double>(buffer_[1][k].data(), hop_size_[1]);
  }
  std::vector<HopSums> sums(outputs_.size());
  for (std::size_t e = 0; e < enabled_.size(); ++e) {
    const std::size_t first = first_output_[e];
    enabled_[e]->consume(hop, std::span<HopSums>(sums.data() + first, enabled_[e]->names().size()));
  }
  const bool full_window = !outputs_.empty() && outputs_.front().have_previous;
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    Output& o = outputs_[k];
    if (o.have_previous) {
      HopSums w = o.previous;
      w += sums[k];
      WindowSample s;
      s.value = w.value(o.statistic);
      s.mean = w.sum / w.n;
      s.rms = std::sqrt(w.sum_sq / w.n);
      s.peak = w.peak;
      o.raw.push_back(s);
    }
    o.previous = sums[k];
    o.have_previous = true;
  }
  hop_start_s_ += options_.hop_s;
  for (int slot = 0; slot < 2; ++slot)
    for (auto& v : buffer_[slot])
      v.erase(v.begin(), v.begin() + static_cast<long>(std::min(v.size(), hop_size_[slot])));
  if (!full_window) return;
  result_.window_end_s.push_back(hop_start_s_);
  result_.windows.emplace_back(outputs_.size());
  const std::size_t w = result_.window_end_s.size() - 1;
  if (!calibrated_ && !options_.reference.empty()) take_reference_baselines();
  if (!calibrated_ && hop_start_s_ > options_.residuals.calibration_s + 1e-9) calibrate();
  if (calibrated_) evaluate(w);
}

void ObserverBank::calibrate() {
  calibrated_ = true;
  // The second half of the calibration segment: generators learn baselines and observers settle
  // in the first. Mean and standard deviation, not median and MAD: residuals of a periodic motion
  // take a few distinct levels per cycle, which robust estimators would call outliers.
  const double from = 0.5 * options_.residuals.calibration_s,
               to = options_.residuals.calibration_s + 1e-9;
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    Output& o = outputs_[k];
    double n = 0, sum = 0, sum_sq = 0;
    std::vector<double> rms;
    for (std::size_t w = 0; w < o.raw.size(); ++w) {
      const double t = result_.window_end_s[w];
      if (t <= from || t > to || !std::isfinite(o.raw[w].value)) continue;
      n += 1;
      sum += o.raw[w].value;
      sum_sq += o.raw[w].value * o.raw[w].value;
      rms.push_back(o.raw[w].rms);
    }
    if (n < 2) continue;
    o.mu = sum / n;
    o.sigma =
        std::max(std::sqrt(std::max(0.0, (sum_sq - sum * sum / n) / (n - 1))), resolution_[k]);
    o.rms0 = std::max(median(rms), 1e-300);
    result_.baselines.push_back({o.name, o.mu, o.sigma, o.rms0});
  }
  // The calibration windows get their features too (no alarms: they define nominal).
  for (std::size_t w = 0; w + 1 < result_.window_end_s.size(); ++w)
    for (std::size_t k = 0; k < outputs_.size(); ++k) {
      const WindowSample& s = outputs_[k].raw[w];
      const double z =
          std::isfinite(s.value) ? (s.value - outputs_[k].mu) / outputs_[k].sigma : 0.0;
      result_.windows[w][k] = {z, s.rms / outputs_[k].rms0, s.rms > 0 ? s.peak / s.rms : 0.0, 0.0};
    }
}

void ObserverBank::take_reference_baselines() {
  calibrated_ = true;
  for (Output& o : outputs_) {
    const auto it = std::find_if(options_.reference.begin(), options_.reference.end(),
                                 [&](const ResidualBaseline& b) { return b.residual == o.name; });
    if (it == options_.reference.end()) {
      o.unreferenced = true;
      result_.disabled.push_back(
          fmt::format("{} not tested: the reference has no baseline for it", o.name));
      continue;
    }
    o.mu = it->mu, o.sigma = it->sigma, o.rms0 = it->rms0;
    result_.baselines.push_back(*it);
  }
}

void ObserverBank::evaluate(std::size_t w) {
  const double threshold = chi_square_threshold_;
  const double t = result_.window_end_s[w];
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    Output& o = outputs_[k];
    const WindowSample& s = o.raw[w];
    const double z = std::isfinite(s.value) && !o.unreferenced ? (s.value - o.mu) / o.sigma : 0.0;
    o.s_plus = std::max(0.0, o.s_plus + z - options_.cusum_drift);
    o.s_minus = std::max(0.0, o.s_minus - z - options_.cusum_drift);
    o.exceed = z * z > threshold ? o.exceed + 1 : 0;
    const double cusum = std::max(o.s_plus, o.s_minus);
    const bool direct = o.statistic == WindowStatistic::kDirect;
    result_.windows[w][k] = {z, direct ? std::abs(z) : s.rms / o.rms0,
                             direct ? 1.0 : (s.rms > 0 ? s.peak / s.rms : 0.0), cusum};
    if (t <= alarms_from_s_ + 1e-9 || o.unreferenced || std::isfinite(o.first_alarm)) continue;
    if (o.exceed >= options_.consecutive || cusum > options_.cusum_threshold) o.first_alarm = t;
  }
}

void ObserverBank::end() {
  std::vector<std::pair<double, std::size_t>> fired;  // (first alarm, output)
  for (std::size_t k = 0; k < outputs_.size(); ++k)
    if (std::isfinite(outputs_[k].first_alarm)) fired.emplace_back(outputs_[k].first_alarm, k);
  std::sort(fired.begin(), fired.end());
  // The alarmed residuals up to time `until` and the one with the largest |z| by then.
  auto decide = [&](double until) {
    std::set<std::string> alarmed;
    std::string dominant;
    double largest = -1.0;
    for (const auto& [t, k] : fired) {
      if (t > until) continue;
      alarmed.insert(outputs_[k].name);
      for (std::size_t w = 0; w < result_.window_end_s.size() && result_.window_end_s[w] <= until;
           ++w) {
        if (result_.window_end_s[w] < t) continue;
        const double z = std::abs(result_.windows[w][k].mean);
        if (z > largest) largest = z, dominant = outputs_[k].name;
      }
    }
    return isolate(alarmed, ema_fault_signatures(), dominant);
  };
  result_.decision = decide(INFINITY);
  for (const auto& [t, k] : fired)
    result_.alarms.push_back(
        {outputs_[k].name, t, decide(t + options_.isolation_horizon_s).points_to});
}

namespace {

// Rows of a rate group: its next `rows` rows into `chunk`, 0 at the end.
class GroupRows {
 public:
  virtual ~GroupRows() = default;
  virtual std::size_t read(std::size_t rows, CsvChunk& chunk) = 0;
};

class CsvGroupRows : public GroupRows {
 public:
  explicit CsvGroupRows(const std::string& path) : reader_(path) {}
  std::size_t read(std::size_t rows, CsvChunk& chunk) override { return reader_.read(rows, chunk); }
  const RecordingCsvReader& reader() const { return reader_; }

 private:
  RecordingCsvReader reader_;
};

class HeldGroupRows : public GroupRows {
 public:
  explicit HeldGroupRows(RateGroup group) : group_(std::move(group)) {}
  std::size_t read(std::size_t rows, CsvChunk& chunk) override {
    const std::size_t n = std::min(rows, group_.size() - next_);
    chunk.time_s.resize(n);
    for (std::size_t k = 0; k < n; ++k) chunk.time_s[k] = group_.time(next_ + k);
    chunk.columns.resize(group_.channels().size());
    for (std::size_t c = 0; c < chunk.columns.size(); ++c) {
      const auto& x = group_.channels()[c].samples;
      chunk.columns[c].assign(x.begin() + static_cast<std::ptrdiff_t>(next_),
                              x.begin() + static_cast<std::ptrdiff_t>(next_ + n));
    }
    next_ += n;
    return n;
  }

 private:
  RateGroup group_;
  std::size_t next_ = 0;
};

}  // namespace

void stream_recording(const std::vector<std::string>& paths, RecordingSink& sink,
                      std::vector<std::string>* notices) {
  std::vector<std::unique_ptr<GroupRows>> groups;
  std::vector<RateGroupLayout> layouts;
  Metadata metadata;
  const auto add_metadata = [&](const Metadata& m) {
    for (const auto& [k, v] : m.entries())
      if (!metadata.find(k)) metadata.set(k, v);
  };
  for (const std::string& p : paths) {
    if (is_mat_path(p)) {
      Recording r = read_recording_mat(p, notices);
      add_metadata(r.metadata);
      for (RateGroup& g : r.groups) {
        RateGroupLayout layout{p, g.sample_rate_hz(), {}, {}};
        for (const Channel& c : g.channels()) {
          layout.names.push_back(c.name);
          layout.si_units.push_back(c.unit);
        }
        layouts.push_back(std::move(layout));
        groups.push_back(std::make_unique<HeldGroupRows>(std::move(g)));
      }
      continue;
    }
    auto csv = std::make_unique<CsvGroupRows>(p);
    const RecordingCsvReader& r = csv->reader();
    layouts.push_back({p, r.sample_rate_hz(), r.channel_names(), r.channel_units()});
    add_metadata(r.metadata());
    if (notices) notices->insert(notices->end(), r.notices().begin(), r.notices().end());
    groups.push_back(std::move(csv));
  }
  sink.begin(metadata, layouts);
  CsvChunk chunk;
  for (bool more = true; more;) {
    more = false;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const auto rows = static_cast<std::size_t>(std::llround(0.5 * layouts[g].sample_rate_hz));
      if (groups[g]->read(rows, chunk) == 0) continue;
      more = true;
      std::vector<std::span<const double>> cols(chunk.columns.begin(), chunk.columns.end());
      sink.write(g, cols);
    }
  }
  sink.end();
}

}  // namespace emadiag
