#include "pneushield/explore/journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "pneushield/core/error.hpp"
#include "pneushield/report/provenance.hpp"

namespace pneushield {
namespace fs = std::filesystem;

namespace {

constexpr const char* kMagic = "# pneushield explore journal v1";
constexpr const char* kChecksumColumn = "line_checksum";
constexpr std::size_t kChecksumDigits = 16;

std::string HeaderText(const JournalHeader& header) {
  Table columns;
  columns.columns = header.columns;
  columns.columns.push_back(kChecksumColumn);
  return std::string(kMagic) + " explore_config_sha256=" + header.explore_config_sha256 + " shard=" + header.shard +
         "\n" + FormatCsv(columns);
}

std::string Checksum(const std::string& payload) { return Sha256Hex(payload).substr(0, kChecksumDigits); }

// A header of n distinct names, for parsing one journal row with ParseCsv.
std::string PlaceholderHeader(std::size_t n) {
  std::string header;
  for (std::size_t i = 0; i < n; ++i) header += (i ? ",c" : "c") + std::to_string(i);
  return header + "\n";
}

bool ParseRow(const std::string& placeholder, std::size_t width, const std::string& line,
              std::vector<TableCell>* row) {
  const auto comma = line.rfind(',');
  if (comma == std::string::npos || line.size() - comma - 1 != kChecksumDigits) return false;
  const std::string payload = line.substr(0, comma);
  if (Checksum(payload) != line.substr(comma + 1)) return false;
  try {
    Table table = ParseCsv(placeholder + payload + "\n", "journal row");
    if (table.rows.size() != 1 || table.rows[0].size() != width) return false;
    *row = std::move(table.rows[0]);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// Parses the text of a journal. *header_complete is false when the text is empty or a prefix of a
// header that was being written when the process died (then there is nothing to recover).
JournalContents ParseJournalText(const std::string& text, const std::string& name, bool* header_complete) {
  JournalContents contents;
  *header_complete = false;
  const auto first = text.find('\n');
  const auto second = first == std::string::npos ? std::string::npos : text.find('\n', first + 1);
  const std::string magic = std::string(kMagic) + " ";
  if (second == std::string::npos) {
    // Empty, or a torn header: only acceptable as a prefix of some header.
    const std::string head = text.substr(0, std::min(text.size(), magic.size()));
    if (magic.compare(0, head.size(), head) == 0) return contents;
    throw InputError(name + ": not a pneushield explore journal (first line must start with '" + kMagic + "')");
  }
  const std::string line1 = text.substr(0, first);
  if (line1.compare(0, magic.size(), magic) != 0)
    throw InputError(name + ":1: not a pneushield explore journal (expected '" + kMagic + " ...')");
  std::istringstream fields(line1.substr(magic.size()));
  std::string field;
  while (fields >> field) {
    const auto eq = field.find('=');
    const std::string key = field.substr(0, eq == std::string::npos ? field.size() : eq);
    const std::string value = eq == std::string::npos ? "" : field.substr(eq + 1);
    if (key == "explore_config_sha256") contents.header.explore_config_sha256 = value;
    else if (key == "shard") contents.header.shard = value;
    else throw InputError(name + ":1: unknown journal header field '" + field + "'");
  }
  if (contents.header.explore_config_sha256.empty() || contents.header.shard.empty())
    throw InputError(name + ":1: journal header lacks explore_config_sha256 or shard");
  Table columns = ParseCsv(text.substr(first + 1, second - first), name);
  if (columns.columns.empty() || columns.columns.back() != kChecksumColumn)
    throw InputError(name + ":2: journal column line must end with '" + kChecksumColumn + "'");
  columns.columns.pop_back();
  contents.header.columns = std::move(columns.columns);
  *header_complete = true;

  const std::size_t width = contents.header.columns.size();
  const std::string placeholder = PlaceholderHeader(width);
  std::size_t pos = second + 1;
  while (pos < text.size()) {
    const auto end = text.find('\n', pos);
    if (end == std::string::npos) break;  // torn last line: no line end
    std::vector<TableCell> row;
    if (!ParseRow(placeholder, width, text.substr(pos, end - pos), &row)) break;
    contents.rows.push_back(std::move(row));
    pos = end + 1;
  }
  contents.valid_bytes = pos;
  contents.discarded_bytes = text.size() - pos;
  return contents;
}

std::string ReadAll(int fd, const fs::path& path) {
  struct stat st;
  if (::fstat(fd, &st) != 0) throw InputError("cannot read journal '" + path.string() + "': " + std::strerror(errno));
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::pread(fd, &text[done], text.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError("cannot read journal '" + path.string() + "': " + std::strerror(errno));
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  text.resize(done);
  return text;
}

void WriteAll(int fd, const std::string& data, const fs::path& path) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError("cannot write journal '" + path.string() + "': " + std::strerror(errno));
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string FormatJournalLine(const std::vector<TableCell>& row) {
  Table table;
  table.columns.assign(row.size(), "x");
  for (const auto& cell : row) {
    if (const auto* s = std::get_if<std::string>(&cell)) {
      PNEUSHIELD_CHECK(s->find_first_of("\r\n") == std::string::npos) << "line break in journal cell '" << *s << "'";
    }
  }
  const std::size_t header_size = FormatCsv(table).size();
  table.rows.push_back(row);
  std::string payload = FormatCsv(table).substr(header_size);
  payload.pop_back();  // '\n'
  return payload + "," + Checksum(payload);
}

JournalContents ReadJournal(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read journal '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  bool complete = false;
  JournalContents contents = ParseJournalText(text.str(), path.string(), &complete);
  if (!complete) throw InputError(path.string() + ": journal has no complete header (empty or torn)");
  return contents;
}

Journal::Journal(fs::path path, JournalHeader header, JournalOptions options)
    : path_(std::move(path)), header_(std::move(header)), options_(options) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) throw InputError("cannot open journal '" + path_.string() + "': " + std::strerror(errno));
  try {
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK)
        throw InputError(path_.string() + ": another pneushield run is writing this journal (same --out folder); "
                         "wait for it or use another --out folder");
      throw InputError("cannot lock journal '" + path_.string() + "': " + std::strerror(errno));
    }
    const std::string text = ReadAll(fd_, path_);
    bool complete = false;
    JournalContents contents = ParseJournalText(text, path_.string(), &complete);
    if (!complete) {
      // New journal, or a header torn by a kill before any row was written.
      if (::ftruncate(fd_, 0) != 0) throw InputError("cannot truncate journal '" + path_.string() + "': " + std::strerror(errno));
      WriteAll(fd_, HeaderText(header_), path_);
      if (::fsync(fd_) != 0) throw InputError("cannot sync journal '" + path_.string() + "': " + std::strerror(errno));
    } else {
      const JournalHeader& found = contents.header;
      if (found.explore_config_sha256 != header_.explore_config_sha256)
        throw InputError(path_.string() + ": journal belongs to a different configuration (its explore_config_sha256 " +
                         found.explore_config_sha256 + ", this run's " + header_.explore_config_sha256 +
                         "); refusing to mix results: use another --out folder, or delete the journal to start over");
      if (found.shard != header_.shard)
        throw InputError(path_.string() + ": journal belongs to shard " + found.shard + ", this run is shard " +
                         header_.shard + "; use one --out folder per shard");
      if (found.columns != header_.columns)
        throw InputError(path_.string() + ": journal columns differ from this run's (written by another version?); "
                         "use another --out folder, or delete the journal to start over");
      recovered_ = std::move(contents.rows);
      discarded_bytes_ = contents.discarded_bytes;
      if (discarded_bytes_ > 0) {
        if (::ftruncate(fd_, static_cast<off_t>(contents.valid_bytes)) != 0 || ::fsync(fd_) != 0)
          throw InputError("cannot truncate journal '" + path_.string() + "': " + std::strerror(errno));
      }
    }
    if (::lseek(fd_, 0, SEEK_END) < 0 || ::fcntl(fd_, F_SETFL, O_APPEND) != 0)
      throw InputError("cannot seek journal '" + path_.string() + "': " + std::strerror(errno));
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  last_sync_ = std::chrono::steady_clock::now();
}

Journal::~Journal() {
  if (fd_ < 0) return;
  ::fdatasync(fd_);
  ::close(fd_);  // releases the lock
}

void Journal::Append(const std::vector<TableCell>& row) {
  PNEUSHIELD_CHECK(row.size() == header_.columns.size())
      << "journal row has " << row.size() << " cells, " << header_.columns.size() << " columns";
  const std::string line = FormatJournalLine(row) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  WriteAll(fd_, line, path_);
  ++unsynced_;
  const auto now = std::chrono::steady_clock::now();
  if (unsynced_ >= options_.sync_every_points ||
      std::chrono::duration<double>(now - last_sync_).count() >= options_.sync_interval_s)
    SyncLocked();
}

void Journal::Sync() {
  std::lock_guard<std::mutex> lock(mutex_);
  SyncLocked();
}

void Journal::SyncLocked() {
  if (::fdatasync(fd_) != 0) throw InputError("cannot sync journal '" + path_.string() + "': " + std::strerror(errno));
  unsynced_ = 0;
  last_sync_ = std::chrono::steady_clock::now();
}

}  // namespace pneushield
