#include "lib/recording.h"

#include <fmt/format.h>

#include "lib/error.h"

namespace emadiag {

void Metadata::set(const std::string& key, const std::string& value) {
  const auto [it, added] = index_.try_emplace(key, entries_.size());
  if (added)
    entries_.emplace_back(key, value);
  else
    entries_[it->second].second = value;
}

const std::string* Metadata::find(const std::string& key) const {
  const auto it = index_.find(key);
  return it == index_.end() ? nullptr : &entries_[it->second].second;
}

RateGroup::RateGroup(double sample_rate_hz, double start_time_s)
    : sample_rate_hz_(sample_rate_hz), start_time_s_(start_time_s) {
  EMADIAG_CHECK(sample_rate_hz > 0.0, "sample rate must be positive");
}

Channel& RateGroup::add(Channel channel) {
  EMADIAG_CHECK(!has(channel.name), "duplicate channel " + channel.name);
  EMADIAG_CHECK(channels_.empty() || channel.samples.size() == size(),
                "channel " + channel.name + " has a different length");
  channel.sample_rate_hz = sample_rate_hz_;
  channel.start_time_s = start_time_s_;
  channels_.push_back(std::move(channel));
  return channels_.back();
}

bool RateGroup::has(const std::string& name) const {
  for (const Channel& c : channels_)
    if (c.name == name) return true;
  return false;
}

namespace {
std::string names_of(const std::vector<Channel>& channels) {
  std::string out;
  for (const Channel& c : channels) out += (out.empty() ? "" : ", ") + c.name;
  return out.empty() ? "none" : out;
}
}  // namespace

const Channel& RateGroup::channel(const std::string& name) const {
  for (const Channel& c : channels_)
    if (c.name == name) return c;
  throw InputError(
      fmt::format("channel '{}' is required but absent (present: {})", name, names_of(channels_)));
}

Channel& RateGroup::channel(const std::string& name) {
  return const_cast<Channel&>(static_cast<const RateGroup&>(*this).channel(name));
}

std::string velocity_derived_from(const std::vector<Recording>& recordings) {
  for (const Recording& r : recordings)
    if (const std::string* from = r.velocity_derived_from()) return *from;
  return "";
}

const RateGroup* Recording::group_of(const std::string& name) const {
  for (const RateGroup& g : groups)
    if (g.has(name)) return &g;
  return nullptr;
}

const Channel& Recording::channel(const std::string& name) const {
  if (const RateGroup* g = group_of(name)) return g->channel(name);
  std::string present;
  for (const RateGroup& g : groups)
    present += (present.empty() ? "" : ", ") + names_of(g.channels());
  throw InputError(
      fmt::format("channel '{}' is required but absent from the recording (present: {})", name,
                  present.empty() ? "none" : present));
}

Recording time_span(const Recording& r, double from_s, double to_s) {
  Recording out;
  out.metadata = r.metadata;
  for (const RateGroup& g : r.groups) {
    std::size_t first = 0, last = 0;  // [first, last)
    while (first < g.size() && g.time(first) < from_s) ++first;
    last = first;
    while (last < g.size() && g.time(last) < to_s) ++last;
    EMADIAG_CHECK(last >= first + 2, "a time span holding two samples of every rate group");
    RateGroup cut(g.sample_rate_hz(), g.time(first));
    for (const Channel& c : g.channels()) {
      Channel k{c.name, c.unit, {}, 0.0, 0.0};
      k.samples.assign(c.samples.begin() + static_cast<std::ptrdiff_t>(first),
                       c.samples.begin() + static_cast<std::ptrdiff_t>(last));
      cut.add(std::move(k));
    }
    out.groups.push_back(std::move(cut));
  }
  return out;
}

}  // namespace emadiag
