#include "pneushield/report/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace fs = std::filesystem;

namespace {

std::atomic<unsigned long> g_unique_counter{0};

// Unique within the process (counter) and across processes (pid).
std::string UniqueSuffix() {
  return std::to_string(::getpid()) + "." + std::to_string(g_unique_counter.fetch_add(1));
}

[[noreturn]] void ThrowWriteError(const fs::path& path, const std::string& what) {
  throw InputError("cannot write '" + path.string() + "': " + what);
}

// Makes a rename durable; best effort because some filesystems refuse fsync on directories.
void FsyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// The whole field (minus surrounding blanks) as a double. from_chars is locale independent and
// exact; it takes no leading '+', so that is skipped by hand.
bool ParseNumber(const std::string& field, double* value) {
  const char* begin = field.data();
  const char* end = begin + field.size();
  while (begin < end && IsBlank(*begin)) ++begin;
  while (end > begin && IsBlank(end[-1])) --end;
  if (begin < end && *begin == '+') {
    ++begin;
    if (begin < end && *begin == '-') return false;
  }
  if (begin == end) return false;
  const auto result = std::from_chars(begin, end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

bool NeedsQuotes(const std::string& s) {
  if (s.find_first_of(",\"\r\n") != std::string::npos) return true;
  double ignored;
  return ParseNumber(s, &ignored);
}

void AppendField(std::string* out, const std::string& s, bool force_quotes) {
  if (!force_quotes && !NeedsQuotes(s)) {
    *out += s;
    return;
  }
  *out += '"';
  for (char c : s) {
    if (c == '"') *out += '"';
    *out += c;
  }
  *out += '"';
}

struct Field {
  std::string text;
  bool quoted = false;
};

// Splits CSV text into records of fields. Lines are counted so that errors can point at them.
class CsvReader {
 public:
  CsvReader(const std::string& text, const std::string& name) : text_(text), name_(name) {}

  // Next non-blank record; false at end of input. *line is where the record starts.
  bool Next(std::vector<Field>* record, std::size_t* line) {
    record->clear();
    while (pos_ < text_.size() && AtLineEnd()) SkipLineEnd();  // blank lines
    if (pos_ >= text_.size()) return false;
    *line = line_;
    while (true) {
      record->push_back(ReadField());
      if (pos_ >= text_.size()) return true;
      if (text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      SkipLineEnd();
      return true;
    }
  }

  [[noreturn]] void Fail(std::size_t line, const std::string& what) const {
    throw InputError(name_ + ":" + std::to_string(line) + ": " + what);
  }

 private:
  bool AtLineEnd() const {
    return text_[pos_] == '\n' || (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n');
  }
  void SkipLineEnd() {
    pos_ += text_[pos_] == '\r' ? 2 : 1;
    ++line_;
  }

  Field ReadField() {
    Field field;
    // Leading blanks before an opening quote are tolerated (hand-written files).
    std::size_t start = pos_;
    while (start < text_.size() && IsBlank(text_[start])) ++start;
    if (start < text_.size() && text_[start] == '"') {
      pos_ = start + 1;
      field.quoted = true;
      const std::size_t open_line = line_;
      while (true) {
        if (pos_ >= text_.size()) Fail(open_line, "unterminated quoted field");
        const char c = text_[pos_++];
        if (c == '"') {
          if (pos_ < text_.size() && text_[pos_] == '"') {
            field.text += '"';
            ++pos_;
            continue;
          }
          break;
        }
        if (c == '\n') ++line_;
        field.text += c;
      }
      while (pos_ < text_.size() && IsBlank(text_[pos_])) ++pos_;
      if (pos_ < text_.size() && text_[pos_] != ',' && !AtLineEnd()) {
        Fail(line_, "unexpected character after closing quote");
      }
      return field;
    }
    while (pos_ < text_.size() && text_[pos_] != ',' && !AtLineEnd()) {
      if (text_[pos_] == '"') Fail(line_, "quote inside an unquoted field (quote the whole field)");
      field.text += text_[pos_++];
    }
    return field;
  }

  const std::string& text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

// Rejects names that would escape the output folder.
fs::path CheckedRelative(const fs::path& dir, const std::string& name) {
  const fs::path relative(name);
  bool ok = !name.empty() && relative.is_relative();
  for (const auto& part : relative) ok = ok && part != "..";
  if (!ok) throw InputError("output file name '" + name + "' must be a relative path inside " + dir.string());
  return dir / relative;
}

void CreateDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create folder '" + dir.string() + "': " + ec.message());
  if (!fs::is_directory(dir, ec)) throw InputError("cannot create folder '" + dir.string() + "': not a folder");
}

// Absolute, normal, without trailing separator, so that parent_path()/filename() mean what they say.
fs::path NormalFolder(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  if (p.filename().empty()) throw InputError("output folder '" + dir.string() + "' has no name");
  return p;
}

// Topmost ancestor of dir (dir included) that does not exist yet; empty when dir exists.
fs::path TopmostMissing(const fs::path& dir) {
  fs::path missing;
  for (fs::path p = dir; !p.empty() && !fs::exists(p); p = p.parent_path()) {
    missing = p;
    if (p == p.parent_path()) break;
  }
  return missing;
}

// A run killed outright (SIGKILL, power loss) cannot remove its staging folder; the next run for the
// same output removes those whose process is gone, so nothing half-written piles up.
void RemoveStaleStaging(const fs::path& final_dir) {
  const std::string prefix = "." + final_dir.filename().string() + ".staging.";
  std::error_code ec;
  for (fs::directory_iterator it(final_dir.parent_path(), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    long long pid = 0;
    const auto parsed = std::from_chars(rest.data(), rest.data() + (dot == std::string::npos ? rest.size() : dot), pid);
    if (parsed.ec != std::errc() || pid <= 0) continue;
    if (pid > 0x7fffffffLL || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) {
      std::error_code remove_ec;
      fs::remove_all(it->path(), remove_ec);
    }
  }
}

fs::path PrepareStaging(const fs::path& final_dir, fs::path* created_ancestor) {
  std::error_code ec;
  RemoveStaleStaging(final_dir);
  if (fs::exists(final_dir, ec) && !fs::is_directory(final_dir, ec)) {
    throw InputError("output folder '" + final_dir.string() + "' exists and is not a folder");
  }
  *created_ancestor = TopmostMissing(final_dir.parent_path());
  return final_dir.parent_path() / ("." + final_dir.filename().string() + ".staging." + UniqueSuffix());
}

}  // namespace

void Table::AddRow(std::vector<TableCell> row) {
  PNEUSHIELD_CHECK(row.size() == columns.size())
      << "row has " << row.size() << " cells, table has " << columns.size() << " columns";
  rows.push_back(std::move(row));
}

std::size_t Table::ColumnIndex(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  std::string available;
  for (const auto& c : columns) available += (available.empty() ? "" : ", ") + c;
  throw InputError("no column '" + name + "' (columns: " + available + ")");
}

std::string FormatCsv(const Table& table) {
  std::string out;
  // A lone empty cell would be a blank line, which the reader skips; quoting keeps the row.
  const bool quote_empty = table.columns.size() == 1;
  auto append_row = [&](const auto& cells, auto&& append_cell) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i > 0) out += ',';
      append_cell(cells[i]);
    }
    out += '\n';
  };
  append_row(table.columns, [&](const std::string& name) { AppendField(&out, name, quote_empty && name.empty()); });
  for (const auto& row : table.rows) {
    PNEUSHIELD_CHECK(row.size() == table.columns.size()) << "row width " << row.size();
    append_row(row, [&](const TableCell& cell) {
      if (const double* number = std::get_if<double>(&cell)) {
        out += FormatNumber(*number);
      } else {
        const auto& s = std::get<std::string>(cell);
        AppendField(&out, s, quote_empty && s.empty());
      }
    });
  }
  return out;
}

Table ParseCsv(const std::string& text, const std::string& name_for_messages) {
  CsvReader reader(text, name_for_messages);
  std::vector<Field> record;
  std::size_t line = 1;
  if (!reader.Next(&record, &line)) reader.Fail(1, "empty file, expected a header line");
  Table table;
  std::set<std::string> seen;
  for (auto& field : record) {
    if (!seen.insert(field.text).second) reader.Fail(line, "duplicate column '" + field.text + "'");
    table.columns.push_back(std::move(field.text));
  }
  while (reader.Next(&record, &line)) {
    if (record.size() != table.columns.size()) {
      reader.Fail(line, "expected " + std::to_string(table.columns.size()) + " fields, found " +
                            std::to_string(record.size()));
    }
    std::vector<TableCell> row;
    row.reserve(record.size());
    for (auto& field : record) {
      double number;
      if (!field.quoted && ParseNumber(field.text, &number)) {
        row.emplace_back(number);
      } else {
        row.emplace_back(std::move(field.text));
      }
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

Table ReadCsvFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError("cannot read '" + path.string() + "': is a folder");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  if (in) contents << in.rdbuf();
  if (!in || in.bad()) throw InputError("cannot read '" + path.string() + "'");
  return ParseCsv(contents.str(), path.string());
}

void WriteFileAtomically(const fs::path& path, const std::string& contents, bool sync_directory) {
  const std::string name = path.filename().string();
  if (name.empty() || name == "." || name == "..") ThrowWriteError(path, "not a file name");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const fs::path temp = dir / ("." + name + ".tmp." + UniqueSuffix());

  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) ThrowWriteError(path, std::strerror(errno));
  auto fail = [&](int error, int open_fd) {
    if (open_fd >= 0) ::close(open_fd);
    ::unlink(temp.c_str());
    ThrowWriteError(path, std::strerror(error));
  };
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(errno, fd);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  // Data must be on disk before the rename publishes it, or a crash can leave an empty file.
  if (::fsync(fd) != 0) fail(errno, fd);
  if (::close(fd) != 0) fail(errno, -1);
  if (::rename(temp.c_str(), path.c_str()) != 0) fail(errno, -1);
  if (sync_directory) FsyncDirectory(dir);
}

OutputDirectory::OutputDirectory(fs::path dir, bool sync_directories)
    : dir_(std::move(dir)), sync_directories_(sync_directories) {
  CreateDirectories(dir_);
}

fs::path OutputDirectory::File(const std::string& name) const { return CheckedRelative(dir_, name); }

void OutputDirectory::WriteText(const std::string& name, const std::string& contents) const {
  const fs::path file = File(name);
  if (file.parent_path() != dir_) CreateDirectories(file.parent_path());
  WriteFileAtomically(file, contents, sync_directories_);
}

void OutputDirectory::WriteJson(const std::string& name, const nlohmann::json& value) const {
  WriteText(name, value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

void OutputDirectory::WriteTable(const std::string& name, const Table& table) const {
  WriteText(name, FormatCsv(table));
}

StagedOutput::StagedOutput(fs::path final_dir)
    : final_dir_(NormalFolder(final_dir)),
      staging_(PrepareStaging(final_dir_, &created_ancestor_), /*sync_directories=*/false) {}

void StagedOutput::Commit() {
  PNEUSHIELD_CHECK(!committed_) << "StagedOutput::Commit called twice for " << final_dir_.string();
  const fs::path& staging = staging_.path();
  // Collect first: renaming while iterating a directory is unspecified.
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(staging, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec)) files.push_back(it->path());
  }
  if (ec) throw InputError("cannot list staging folder '" + staging.string() + "': " + ec.message());

  CreateDirectories(final_dir_);
  std::set<fs::path> touched_dirs;
  for (const auto& file : files) {
    const fs::path target = final_dir_ / file.lexically_relative(staging);
    CreateDirectories(target.parent_path());
    if (::rename(file.c_str(), target.c_str()) != 0) ThrowWriteError(target, std::strerror(errno));
    touched_dirs.insert(target.parent_path());
  }
  for (const auto& dir : touched_dirs) FsyncDirectory(dir);
  committed_ = true;
  fs::remove_all(staging, ec);
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  fs::remove_all(staging_.path(), ec);
  if (committed_ || created_ancestor_.empty()) return;
  // Remove the parents the constructor created, innermost first; stops at the first non-empty one.
  for (fs::path p = staging_.path().parent_path();; p = p.parent_path()) {
    if (!fs::remove(p, ec) || ec) break;
    if (p == created_ancestor_ || p == p.parent_path()) break;
  }
}

}  // namespace pneushield
