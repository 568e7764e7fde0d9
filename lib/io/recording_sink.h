#pragma once
// Where a streaming producer (the test-stand simulator, a converter) puts a recording, chunk by
// chunk: to CSV files or MAT-files (one per rate group) or to memory. Memory use is the producer's
// chunk, not the recording's length, unless the sink is the in-memory one.
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "lib/io/recording_csv.h"
#include "lib/io/recording_mat.h"
#include "lib/recording.h"
#include "lib/units.h"

namespace emadiag {

struct RateGroupLayout {
  std::string label;  ///< file tag, e.g. "3k"
  double sample_rate_hz;
  std::vector<std::string> names;
  std::vector<std::string> si_units;
};

class RecordingSink {
 public:
  virtual ~RecordingSink() = default;
  virtual void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) = 0;
  /// Next rows of group g; columns in layout order, SI.
  virtual void write(std::size_t g, const std::vector<std::span<const double>>& columns) = 0;
  /// Completes the recording (files appear only now).
  virtual void end() = 0;
};

/// Collects everything into a Recording.
class MemoryRecordingSink : public RecordingSink {
 public:
  void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) override;
  void write(std::size_t g, const std::vector<std::span<const double>>& columns) override;
  void end() override {}
  Recording& recording() { return recording_; }

 private:
  Recording recording_;
};

/// How one channel is written: its unit (SI when absent) and fixed decimals (-1: the writer's
/// significant digits).
struct CsvChannelFormat {
  std::string channel;
  std::optional<Unit> unit;
  int decimals = -1;
};

/// Writes DIR/STEM.<label>.csv per group; channels without a format are written in SI with the
/// options' significant digits.
class CsvRecordingSink : public RecordingSink {
 public:
  CsvRecordingSink(std::string directory, std::string stem,
                   std::vector<CsvChannelFormat> formats = {}, CsvWriteOptions options = {});
  void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) override;
  void write(std::size_t g, const std::vector<std::span<const double>>& columns) override;
  void end() override;
  std::vector<std::string> paths() const;

 private:
  std::string directory_, stem_;
  std::vector<CsvChannelFormat> formats_;
  CsvWriteOptions options_;
  std::vector<std::string> paths_;
  std::vector<std::unique_ptr<RecordingCsvWriter>> writers_;
};

/// Writes DIR/STEM.<label>.mat per group (lib/io/recording_mat.h), in the formats' units (SI
/// when absent; their decimals do not apply). A MAT-file is written whole: the sink holds the
/// recording in memory until end().
class MatRecordingSink : public RecordingSink {
 public:
  MatRecordingSink(std::string directory, std::string stem,
                   std::vector<CsvChannelFormat> formats = {}, MatWriteOptions options = {});
  void begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) override;
  void write(std::size_t g, const std::vector<std::span<const double>>& columns) override;
  void end() override;
  std::vector<std::string> paths() const { return paths_; }

 private:
  std::string directory_, stem_;
  MatWriteOptions options_;
  std::vector<std::string> paths_;
  MemoryRecordingSink held_;
};

}  // namespace emadiag
