#pragma once
// Recording a trial: a per-cycle CSV (columns in docs/sim.md) written through a 1 MiB buffer
// opened at setup, and the summary.json writer. Both are whole or absent (output_file.hpp): the
// CSV appears under its name only when close() succeeds. A Trial given no recorder records nothing
// and allocates nothing per cycle; with one, each cycle formats one row into a fixed buffer (no
// allocation) — I/O stays in the runner, never in the skill.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "baton/sim/output_file.hpp"
#include "baton/sim/trial.hpp"

namespace baton::sim {

/// The most a Recorder writes for one trial [bytes]: 1 GiB, about 20 minutes of simulated time
/// at 1 kHz (a row is about 900 bytes). Beyond it, recording stops and close() throws.
inline constexpr std::uint64_t kMaxRecordingBytes = std::uint64_t{1} << 30;

/// Writes a trial's trial.csv, one row per control cycle (columns: csv_columns(), docs/sim.md),
/// whole or not at all (a temporary file renamed by close()).
class Recorder {
 public:
  /// Opens a temporary file beside `csv_file` and writes the header. Throws baton::Error if it
  /// cannot. `max_bytes` is the recording's size limit [bytes] (tests set a small one).
  explicit Recorder(const std::filesystem::path& csv_file,
                    std::uint64_t max_bytes = kMaxRecordingBytes);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// One row for the cycle that just ended; `events` is a short description or empty. Every row
  /// is written whole, whatever its values (no allocation).
  void record(const Trial& trial, const char* events) noexcept;
  /// Flushes and renames the file to its name. Throws baton::Error (and leaves no file) on a
  /// write error or when the recording reached its limit (`max_bytes`). Without close(), the
  /// destructor removes the temporary file.
  void close();
  /// Rows written so far.
  std::uint64_t rows() const noexcept { return rows_; }
  /// The file written (its final name).
  const std::filesystem::path& file() const noexcept { return file_.path(); }

 private:
  OutputFile file_;
  std::vector<char> buffer_;
  std::uint64_t rows_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t max_bytes_;
  bool error_ = false;
  bool full_ = false;
};

/// The CSV's column names, in order.
const std::vector<std::string>& csv_columns();

/// summary.json text (2-space indent).
std::string summary_json(const TrialSummary& summary);
/// Writes summary_json to `file`; throws baton::Error naming it if it cannot.
void write_summary(const TrialSummary& summary, const std::filesystem::path& file);

}  // namespace baton::sim
