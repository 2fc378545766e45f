#pragma once
// The journal of an exploration: every finished point is appended as one line, so a run that is
// killed (SIGKILL included) and restarted with the same command continues where it stopped.
//
// Format (text, '\n' line ends):
//   line 1: "# pneushield explore journal v1 explore_config_sha256=<64 hex> shard=<i>/<N>"
//   line 2: the result columns as a CSV header, then ",line_checksum"
//   then one line per finished point: the row's cells as CSV (shortest round-trip numbers, so the
//   row reads back bit for bit), then "," and the first 16 hex digits of the SHA-256 of the cells'
//   text before that comma.
// A line counts only when it ends with '\n' and its checksum matches; the first line that does not
// (a line torn by a kill, or garbage after a crash) ends the valid part, and reopening the journal
// cuts the file back to the end of the last valid line before appending. Rows are written with one
// write() each as soon as a point finishes (a killed process loses nothing written; the kernel keeps
// it) and fdatasync'ed in batches (every sync_every_points rows or sync_interval_s seconds, and on
// close), which bounds what a power loss can take.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "pneushield/report/output.hpp"

namespace pneushield {

struct JournalHeader {
  std::string explore_config_sha256;
  std::string shard;  // "i/N"
  std::vector<std::string> columns;
};

struct JournalOptions {
  int sync_every_points = 64;
  double sync_interval_s = 1.0;
};

struct JournalContents {
  JournalHeader header;
  std::vector<std::vector<TableCell>> rows;  // valid rows, in file order
  std::size_t valid_bytes = 0;               // length of the valid prefix (headers + valid rows)
  std::size_t discarded_bytes = 0;           // bytes after it (torn or corrupt lines)
};

// Reads a journal without changing it. InputError when the file cannot be read or its two header
// lines are not a journal's (a journal whose header itself was torn is reported the same way).
JournalContents ReadJournal(const std::filesystem::path& path);

// One line of the journal for a row (without the '\n'); exposed for tests.
std::string FormatJournalLine(const std::vector<TableCell>& row);

class Journal {
 public:
  // Opens the journal for appending, creating it with `header` when missing or empty. An existing
  // journal must carry the same config hash, shard and columns, else InputError naming the path, both
  // hashes (or shards) and what to do. Takes an exclusive lock (flock) for the lifetime of the object:
  // a second process on the same journal gets InputError. A torn tail is cut off (discarded_bytes()).
  Journal(std::filesystem::path path, JournalHeader header, JournalOptions options = {});
  ~Journal();  // syncs and closes; never throws
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::vector<TableCell>>& recovered_rows() const { return recovered_; }
  std::size_t discarded_bytes() const { return discarded_bytes_; }

  // Thread-safe. Strings in the row must not hold line breaks (PNEUSHIELD_CHECK). Throws InputError
  // when the write fails (disk full, ...).
  void Append(const std::vector<TableCell>& row);
  // fdatasync now. Thread-safe.
  void Sync();

 private:
  void SyncLocked();

  std::filesystem::path path_;
  JournalHeader header_;
  JournalOptions options_;
  int fd_ = -1;
  std::vector<std::vector<TableCell>> recovered_;
  std::size_t discarded_bytes_ = 0;
  std::mutex mutex_;
  int unsynced_ = 0;
  std::chrono::steady_clock::time_point last_sync_;
};

}  // namespace pneushield
