#include "lib/io/recording_sink.h"

#include <fmt/format.h>

#include "lib/error.h"

namespace emadiag {

void MemoryRecordingSink::begin(const Metadata& metadata,
                                const std::vector<RateGroupLayout>& groups) {
  recording_ = Recording();
  recording_.metadata = metadata;
  for (const RateGroupLayout& layout : groups) {
    RateGroup group(layout.sample_rate_hz, 0.0);
    for (std::size_t k = 0; k < layout.names.size(); ++k)
      group.add(Channel{layout.names[k], layout.si_units[k], {}});
    recording_.groups.push_back(std::move(group));
  }
}

void MemoryRecordingSink::write(std::size_t g,
                                const std::vector<std::span<const double>>& columns) {
  auto& channels = recording_.groups.at(g).channels();
  EMADIAG_CHECK(columns.size() == channels.size(), "one column per channel");
  for (std::size_t k = 0; k < columns.size(); ++k)
    channels[k].samples.insert(channels[k].samples.end(), columns[k].begin(), columns[k].end());
}

CsvRecordingSink::CsvRecordingSink(std::string directory, std::string stem,
                                   std::vector<CsvChannelFormat> formats, CsvWriteOptions options)
    : directory_(std::move(directory)),
      stem_(std::move(stem)),
      formats_(std::move(formats)),
      options_(std::move(options)) {}

void CsvRecordingSink::begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) {
  writers_.clear();
  paths_.clear();
  for (const RateGroupLayout& layout : groups) {
    std::vector<Unit> units;
    CsvWriteOptions options = options_;
    options.decimals.assign(layout.names.size(), -1);
    for (std::size_t k = 0; k < layout.names.size(); ++k) {
      const auto si = find_unit(layout.si_units[k]);
      EMADIAG_CHECK(si.has_value(), "SI unit " + layout.si_units[k]);
      Unit u = *si;
      for (const CsvChannelFormat& f : formats_) {
        if (f.channel != layout.names[k]) continue;
        if (f.unit) u = *f.unit;
        options.decimals[k] = f.decimals;
      }
      units.push_back(u);
    }
    paths_.push_back(fmt::format("{}/{}.{}.csv", directory_, stem_, layout.label));
    writers_.push_back(std::make_unique<RecordingCsvWriter>(
        paths_.back(), metadata, layout.names, units, layout.sample_rate_hz, 0.0, options));
  }
}

void CsvRecordingSink::write(std::size_t g, const std::vector<std::span<const double>>& columns) {
  writers_.at(g)->write(columns);
}

void CsvRecordingSink::end() {
  for (auto& w : writers_) w->commit();
  writers_.clear();
}

std::vector<std::string> CsvRecordingSink::paths() const {
  return paths_;
}

MatRecordingSink::MatRecordingSink(std::string directory, std::string stem,
                                   std::vector<CsvChannelFormat> formats, MatWriteOptions options)
    : directory_(std::move(directory)), stem_(std::move(stem)), options_(std::move(options)) {
  for (const CsvChannelFormat& f : formats)
    if (f.unit) options_.units.insert_or_assign(f.channel, *f.unit);
}

void MatRecordingSink::begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) {
  paths_.clear();
  for (const RateGroupLayout& layout : groups) {
    paths_.push_back(fmt::format("{}/{}.{}.mat", directory_, stem_, layout.label));
  }
  held_.begin(metadata, groups);
}

void MatRecordingSink::write(std::size_t g, const std::vector<std::span<const double>>& columns) {
  held_.write(g, columns);
}

void MatRecordingSink::end() {
  Recording& r = held_.recording();
  for (std::size_t g = 0; g < r.groups.size(); ++g) {
    Recording one;
    one.metadata = r.metadata;
    one.groups.push_back(std::move(r.groups[g]));
    write_recording_mat(paths_[g], one, options_);
  }
  held_.begin({}, {});
}

}  // namespace emadiag
