#pragma once
// Recordings: named, unit-carrying, uniformly sampled channels, grouped by sample rate.
//
// A RateGroup is what one CSV file holds: channels sharing a sample rate, a start time and a
// length. A Recording is one or more rate groups of the same run (3 kHz and 24 kHz on the test
// stand) with the run's metadata (`# key: value` lines: scenario, class, onset, condition, ...).
// Values are SI.
#include <cstddef>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace emadiag {

/// Ordered `key: value` pairs, as they stood in the file.
class Metadata {
 public:
  void set(const std::string& key, const std::string& value);
  /// The value of key, or nullptr.
  const std::string* find(const std::string& key) const;
  const std::vector<std::pair<std::string, std::string>>& entries() const { return entries_; }

 private:
  std::vector<std::pair<std::string, std::string>> entries_;
  std::unordered_map<std::string, std::size_t> index_;  // key -> its entry (set in O(1))
};

/// A uniformly sampled channel: sample k was taken at start_time_s + k / sample_rate_hz.
struct Channel {
  std::string name;  ///< canonical quantity, e.g. "temp_nut" (no unit suffix)
  std::string unit;  ///< SI suffix, e.g. "K"
  std::vector<double> samples;
  double sample_rate_hz = 0.0;  ///< set from its RateGroup when added to one
  double start_time_s = 0.0;
};

class RateGroup {
 public:
  RateGroup() = default;
  RateGroup(double sample_rate_hz, double start_time_s);

  double sample_rate_hz() const { return sample_rate_hz_; }
  double start_time_s() const { return start_time_s_; }
  /// Time of sample k: start + k / rate.
  double time(std::size_t k) const {
    return start_time_s_ + static_cast<double>(k) / sample_rate_hz_;
  }
  std::size_t size() const { return channels_.empty() ? 0 : channels_.front().samples.size(); }
  double duration_s() const { return static_cast<double>(size()) / sample_rate_hz_; }

  /// Adds a channel; its length must match the others'.
  Channel& add(Channel channel);
  bool has(const std::string& name) const;
  /// The channel named so; InputError naming it (and what there is) when absent.
  const Channel& channel(const std::string& name) const;
  Channel& channel(const std::string& name);
  const std::vector<Channel>& channels() const { return channels_; }
  std::vector<Channel>& channels() { return channels_; }

 private:
  double sample_rate_hz_ = 1.0;
  double start_time_s_ = 0.0;
  std::vector<Channel> channels_;
};

class Recording {
 public:
  Metadata metadata;
  std::vector<RateGroup> groups;

  /// The group that holds channel `name`, or nullptr.
  const RateGroup* group_of(const std::string& name) const;
  bool has(const std::string& name) const { return group_of(name) != nullptr; }
  /// InputError naming the channel when no group holds it.
  const Channel& channel(const std::string& name) const;
  /// What the speed was derived from (`velocity_derived_from` in the metadata, written by a
  /// column mapping that computed it from the rod position or its command), or nullptr when it
  /// was measured. Such a speed restates the rod: no motor-side channel.
  const std::string* velocity_derived_from() const {
    return metadata.find("velocity_derived_from");
  }
};

/// The first of the recordings' velocity_derived_from, or empty when every speed was measured.
std::string velocity_derived_from(const std::vector<Recording>& recordings);

/// The part of `r` sampled in [from_s, to_s) (sample times as RateGroup::time), every rate group
/// cut alike and started at its first kept sample, the metadata kept. Precondition: every group
/// keeps at least two samples.
Recording time_span(const Recording& r, double from_s, double to_s);

}  // namespace emadiag
