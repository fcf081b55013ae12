#pragma once
// Output files that are whole or absent: written to a temporary name beside the target and
// renamed over it only when complete. A failed or interrupted write (an error, an exception, a
// full disk) leaves the previous file, if any, untouched and no partial file behind.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace baton::sim {

/// One output file being written. The text goes to `.<name>.tmp.<pid>` in the target's folder;
/// commit() flushes, closes and renames it to the target; destroyed uncommitted, it removes the
/// temporary file. Setup-time only (allocates, throws baton::Error naming the target).
class OutputFile {
 public:
  /// Creates the temporary file. Throws baton::Error if it cannot.
  explicit OutputFile(std::filesystem::path path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// The open temporary file (nullptr after commit or discard). Writes through it are checked at
  /// commit().
  std::FILE* stream() const noexcept { return file_; }
  /// Appends text; throws baton::Error on a write error.
  void write(std::string_view text);
  /// Flushes and closes the temporary file, then renames it to path(). Throws baton::Error (and
  /// removes the temporary file) if any write failed.
  void commit();
  /// Closes and removes the temporary file; the target stays as it was.
  void discard() noexcept;

  /// The target file (the name it gets when committed).
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  // Flushes and closes the temporary file; throws (after discarding) on an error.
  void close_temporary();
  friend void write_output_files(
      const std::vector<std::pair<std::filesystem::path, std::string>>& files);

  std::filesystem::path path_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
};

/// Writes `text` to `path` whole or not at all. Throws baton::Error naming the file.
void write_output_file(const std::filesystem::path& path, std::string_view text);

/// Writes several files (path, text) so that either all of them are replaced or, if any cannot
/// be written, none is: every temporary file is complete before the first rename. Throws
/// baton::Error naming the file that failed.
void write_output_files(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// Creates `dir` if needed and checks that a file can be created in it, so that an unwritable
/// output folder is reported before any work. Throws baton::Error naming the folder.
void check_output_folder(const std::filesystem::path& dir);

}  // namespace baton::sim
