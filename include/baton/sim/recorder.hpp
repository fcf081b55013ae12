#pragma once
// Recording a trial: a per-cycle CSV (columns in docs/sim.md) written through a 1 MiB buffer
// opened at setup, and the summary.json writer. A Trial given no recorder records nothing and
// allocates nothing per cycle; with one, each cycle formats one row into a fixed buffer
// (no allocation) — I/O stays in the runner, never in the skill.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "baton/sim/trial.hpp"

namespace baton::sim {

class Recorder {
 public:
  /// Opens (truncates) the CSV file and writes the header. Throws baton::Error if it cannot.
  explicit Recorder(const std::filesystem::path& csv_file);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// One row for the cycle that just ended; `events` is a short description or empty.
  void record(const Trial& trial, const char* events) noexcept;
  /// Flushes and closes; throws baton::Error on a write error.
  void close();
  std::uint64_t rows() const noexcept { return rows_; }
  const std::filesystem::path& file() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::uint64_t rows_ = 0;
  bool error_ = false;
};

/// The CSV's column names, in order.
const std::vector<std::string>& csv_columns();

/// summary.json text (2-space indent).
std::string summary_json(const TrialSummary& summary);
/// Writes summary_json to `file`; throws baton::Error naming it if it cannot.
void write_summary(const TrialSummary& summary, const std::filesystem::path& file);

}  // namespace baton::sim
