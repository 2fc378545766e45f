#pragma once
// Output files of a run: CSV tables that round-trip exactly, atomic file writes, and staged output
// folders so that a failed run leaves no partial results behind.
#include <cstddef>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace pneushield {

// A table cell is a number or a string. Numbers are written with the shortest representation that
// round-trips (FormatNumber from core/error.hpp), so tables compare bit for bit after re-reading.
using TableCell = std::variant<double, std::string>;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<TableCell>> rows;

  // PNEUSHIELD_CHECK that the row has one cell per column.
  void AddRow(std::vector<TableCell> row);
  // Throws InputError naming the missing column and listing the available ones.
  std::size_t ColumnIndex(const std::string& name) const;
};

// RFC 4180 with '\n' line ends. The header is the column names. Strings are quoted when they contain
// , " CR or LF, and also when they would otherwise re-read as a number (e.g. "1.5", "nan"), so the
// cell type survives a round trip.
std::string FormatCsv(const Table& table);

// Parses CSV with a header line. An unquoted field becomes a double when all of it (ignoring
// surrounding spaces/tabs) parses as one, including nan/inf; anything else, and every quoted field,
// is a string. Accepts '\n' and "\r\n"; blank lines are skipped. Errors are InputError
// "<name_for_messages>:<line>: ..." with the 1-based line where the record starts.
Table ParseCsv(const std::string& text, const std::string& name_for_messages);

// ParseCsv on the file's contents, messages naming the path. InputError when unreadable.
Table ReadCsvFile(const std::filesystem::path& path);

// Writes path atomically: a temp file ".<name>.tmp.<pid>.<counter>" in the same directory, fsync,
// rename over the target, and (with sync_directory) fsync the directory so the rename survives a
// crash. Readers see either the old or the new file, never a partial one. Throws InputError naming
// the path on failure (the parent directory must exist). Never leaves the temp file behind.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& contents, bool sync_directory = true);

// Output folder of one run. Creates the folder (and parents). Every write is atomic. Names are
// relative paths inside the folder ("fit.json", "plots/loop.svg"); subfolders are created on demand;
// absolute names and ".." are rejected with InputError.
class OutputDirectory {
 public:
  // sync_directories = false for a staging folder, whose entries only count once Commit has moved
  // them (and synced the final folders): it saves one fsync per file.
  explicit OutputDirectory(std::filesystem::path dir, bool sync_directories = true);

  const std::filesystem::path& path() const { return dir_; }
  std::filesystem::path File(const std::string& name) const;

  void WriteText(const std::string& name, const std::string& contents) const;
  // dump(2) + "\n"; invalid UTF-8 in strings is replaced rather than failing the run.
  void WriteJson(const std::string& name, const nlohmann::json& value) const;
  void WriteTable(const std::string& name, const Table& table) const;

 private:
  std::filesystem::path dir_;
  bool sync_directories_ = true;
};

// Staging for "no partial outputs": a job writes all its files into a hidden staging folder next to
// the final folder (".<final>.staging.<pid>.<counter>", same filesystem so renames are atomic) and
// Commit() moves them into place at the end, one rename per file; files already in the final folder
// that the job did not write are kept. The destructor without Commit removes the staging folder and
// any parent folders the constructor had to create, so a failed run leaves nothing new behind.
class StagedOutput {
 public:
  explicit StagedOutput(std::filesystem::path final_dir);
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  ~StagedOutput();

  const OutputDirectory& staging() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_dir_; }
  // Throws InputError if a file cannot be moved (files moved before the failure stay moved).
  // PNEUSHIELD_CHECK against a second Commit.
  void Commit();

 private:
  std::filesystem::path final_dir_;
  std::filesystem::path created_ancestor_;  // topmost parent folder we created; empty if none
  OutputDirectory staging_;
  bool committed_ = false;
};

}  // namespace pneushield
