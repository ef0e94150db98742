// Run output shared by every solver: the output folder, CSV time series, summary.json.
// Each writer keeps what it has written readable at all times: CSV rows are flushed as they are
// written, summary.json is replaced atomically (write to a temporary, then rename).
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace fsi {

/// Creates `dir` (and parents); throws InputError naming it when that fails.
void make_output_dir(const std::string& dir);
/// Writes `text` to `path` atomically.
void write_file_atomic(const std::string& path, const std::string& text);

class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  /// Continues a file a restarted run wrote before (checkpoint): keeps its first `resume_bytes`
  /// bytes (the rows up to the checkpoint; rows written after it are dropped, so that none is
  /// duplicated) and appends. InputError when the file is missing, shorter, or its header names
  /// other columns.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns,
            std::uint64_t resume_bytes);
  void row(const std::vector<double>& values);
  /// Bytes written so far (header included): what a checkpoint records for resuming.
  std::uint64_t bytes();
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::ofstream out_;
  std::vector<std::string> columns_;
  std::string path_;
};

/// A flat-or-nested JSON object with keys in insertion order.
class Json {
 public:
  using Value = std::variant<std::nullptr_t, bool, std::int64_t, double, std::string, Json,
                             std::vector<double>>;
  Json& set(const std::string& key, Value v);
  std::string dump(int indent = 2) const;
  bool has(const std::string& key) const;
  const Value& at(const std::string& key) const;

 private:
  void dump_to(std::string& out, int indent, int level) const;
  std::vector<std::pair<std::string, Value>> items_;
};

/// Writes summary.json in `dir` atomically.
void write_summary(const std::string& dir, const Json& summary);

/// Progress on stderr: step, simulated time, steps/s and an ETA, at most every `interval_s`.
class Progress {
 public:
  Progress(std::string label, double end_time, double interval_s = 5.0);
  void update(std::int64_t step, double t);
  /// Wall-clock seconds since the first update.
  double elapsed() const;

 private:
  std::string label_;
  double end_time_;
  double interval_s_;
  double start_;
  double last_print_;
  // The segment's first update (a restarted run starts at its checkpoint's step and time): the
  // rate and the ETA count from it, not from step 0.
  bool first_ = true;
  std::int64_t step0_ = 0;
  double t0_ = 0;
};

/// Monotonic wall clock in seconds.
double wall_seconds();

}  // namespace fsi
