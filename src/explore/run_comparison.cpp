#include "pneushield/explore/run_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "pneushield/config/experiment.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace fs = std::filesystem;

namespace {

std::string CellText(const TableCell& cell) {
  if (const double* v = std::get_if<double>(&cell)) return FormatNumber(*v);
  return "\"" + std::get<std::string>(cell) + "\"";
}

bool CellsEqual(const TableCell& a, const TableCell& b) {
  if (a.index() != b.index()) return false;
  if (const double* x = std::get_if<double>(&a)) {
    const double y = std::get<double>(b);
    return *x == y || (std::isnan(*x) && std::isnan(y));
  }
  return std::get<std::string>(a) == std::get<std::string>(b);
}

std::string Short(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string Child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

void CompareJsonInto(const nlohmann::json& a, const nlohmann::json& b, const RunComparisonOptions& options,
                     const std::string& path, const std::vector<std::pair<std::string, std::string>>& replacements,
                     std::vector<std::string>* out) {
  const std::string where = path.empty() ? "(top level)" : path;
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const auto& key : keys) {
      if (std::find(options.skipped_keys.begin(), options.skipped_keys.end(), key) != options.skipped_keys.end()) continue;
      if (std::any_of(options.skipped_key_suffixes.begin(), options.skipped_key_suffixes.end(),
                      [&](const std::string& suffix) { return EndsWith(key, suffix); }))
        continue;
      if (!a.contains(key)) out->push_back(Child(path, key) + ": only in the reproduction");
      else if (!b.contains(key)) out->push_back(Child(path, key) + ": missing in the reproduction");
      else CompareJsonInto(a[key], b[key], options, Child(path, key), replacements, out);
    }
    return;
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size())
      out->push_back(where + ": " + std::to_string(a.size()) + " elements vs " + std::to_string(b.size()));
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
      CompareJsonInto(a[i], b[i], options, path + "[" + std::to_string(i) + "]", replacements, out);
    return;
  }
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    const bool equal = x == y || (std::isnan(x) && std::isnan(y)) ||
                       std::abs(x - y) <= options.json_relative_tolerance * std::max(std::abs(x), std::abs(y));
    if (!equal) out->push_back(where + ": " + Short(a) + " vs " + Short(b));
    return;
  }
  if (a.is_string() && b.is_string()) {
    std::string s = b.get<std::string>();
    for (const auto& [from, to] : replacements) {
      if (from.empty()) continue;
      for (std::size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
        s.replace(pos, from.size(), to);
    }
    if (s != a.get<std::string>()) out->push_back(where + ": " + Short(a) + " vs " + Short(b));
    return;
  }
  if (a != b) out->push_back(where + ": " + Short(a) + " vs " + Short(b));
}

// Regular files under dir (relative, '/' separated), skipping hidden entries (staging and temp files).
std::vector<std::string> ListFiles(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, ec), end;
  if (ec) throw InputError("cannot list '" + dir.string() + "': " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw InputError("cannot list '" + dir.string() + "': " + ec.message());
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] == '.') {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(it->path().lexically_relative(dir).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

// Up to 40 characters either side of position pos.
std::string Excerpt(const std::string& line, std::size_t pos) {
  constexpr std::size_t kContext = 40;
  const std::size_t from = pos > kContext ? pos - kContext : 0;
  std::string text = line.substr(from, 2 * kContext);
  return "\"" + std::string(from > 0 ? "..." : "") + text + (from + 2 * kContext < line.size() ? "..." : "") + "\"";
}

}  // namespace

std::vector<std::string> CompareTextLines(const std::string& original, const std::string& reproduced,
                                          std::size_t max_listed, std::size_t* unlisted) {
  std::vector<std::string> out;
  std::size_t extra = 0;
  const std::vector<std::string> a = Lines(original), b = Lines(reproduced);
  if (a.size() != b.size()) out.push_back(std::to_string(a.size()) + " lines vs " + std::to_string(b.size()));
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] == b[i]) continue;
    if (out.size() >= max_listed) {
      ++extra;
      continue;
    }
    std::size_t pos = 0;
    while (pos < a[i].size() && pos < b[i].size() && a[i][pos] == b[i][pos]) ++pos;
    out.push_back("line " + std::to_string(i + 1) + ": " + Excerpt(a[i], pos) + " vs " + Excerpt(b[i], pos));
  }
  if (unlisted) *unlisted = extra;
  return out;
}

std::vector<std::string> CompareTables(const Table& a, const Table& b, std::size_t max_listed, std::size_t* unlisted) {
  std::vector<std::string> out;
  std::size_t extra = 0;
  auto add = [&](std::string line) {
    if (out.size() < max_listed) out.push_back(std::move(line));
    else ++extra;
  };
  if (a.columns != b.columns) {
    add("columns differ: [" + Join(a.columns) + "] vs [" + Join(b.columns) + "]");
    if (unlisted) *unlisted = extra;
    return out;
  }
  if (a.rows.size() != b.rows.size())
    add(std::to_string(a.rows.size()) + " rows vs " + std::to_string(b.rows.size()));
  const bool has_index = !a.columns.empty() && a.columns[0] == "index";
  for (std::size_t r = 0; r < std::min(a.rows.size(), b.rows.size()); ++r) {
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      if (CellsEqual(a.rows[r][c], b.rows[r][c])) continue;
      std::string where = "row " + std::to_string(r + 1);
      if (has_index) where += " (index " + CellText(a.rows[r][0]) + ")";
      add(where + ", column " + a.columns[c] + ": " + CellText(a.rows[r][c]) + " vs " + CellText(b.rows[r][c]));
    }
  }
  if (unlisted) *unlisted = extra;
  return out;
}

std::vector<std::string> CompareJson(const nlohmann::json& original, const nlohmann::json& reproduced,
                                     const RunComparisonOptions& options, const std::string& path,
                                     const std::vector<std::pair<std::string, std::string>>& path_replacements) {
  std::vector<std::string> out;
  CompareJsonInto(original, reproduced, options, path, path_replacements, &out);
  return out;
}

bool RunComparison::equal() const {
  return missing.empty() && extra.empty() &&
         std::all_of(files.begin(), files.end(), [](const FileComparison& f) { return f.equal(); });
}

std::string RunComparison::Report() const {
  std::ostringstream out;
  std::size_t differing = 0;
  for (const auto& f : files) {
    if (f.equal()) continue;
    ++differing;
    for (const auto& d : f.differences) out << "  " << f.file << ": " << d << "\n";
    if (f.unlisted_differences) out << "  " << f.file << ": ... and " << f.unlisted_differences << " more differences\n";
  }
  for (const auto& m : missing) out << "  " << m << ": missing in the reproduction\n";
  for (const auto& e : extra) out << "  " << e << ": only in the reproduction\n";
  if (equal()) {
    out << "reproduced: " << files.size() << " tables, JSON outputs and reports equal";
  } else {
    out << "NOT reproduced: " << differing << " of " << files.size() << " files differ";
    if (!missing.empty()) out << ", " << missing.size() << " missing";
    if (!extra.empty()) out << ", " << extra.size() << " extra";
  }
  if (!not_compared.empty()) out << " (" << not_compared.size() << " other files, e.g. plots, not compared)";
  out << "\n";
  return out.str();
}

nlohmann::json RunComparison::ToJson() const {
  nlohmann::json files_json = nlohmann::json::array();
  for (const auto& f : files)
    files_json.push_back({{"file", f.file}, {"equal", f.equal()}, {"differences", f.differences},
                          {"unlisted_differences", f.unlisted_differences}});
  return {{"equal", equal()}, {"files", files_json}, {"missing", missing}, {"extra", extra},
          {"not_compared", not_compared}};
}

RunComparison CompareRunFolders(const fs::path& original, const fs::path& reproduced, const RunComparisonOptions& options) {
  for (const auto& dir : {original, reproduced})
    if (!fs::is_directory(dir)) throw InputError("'" + dir.string() + "' is not a folder");
  auto skipped = [&](const std::string& file) {
    const std::string name = fs::path(file).filename().string();
    return std::find(options.skipped_files.begin(), options.skipped_files.end(), name) != options.skipped_files.end();
  };
  auto compared = [&](const std::string& file) {
    return EndsWith(file, ".csv") || EndsWith(file, ".json") || EndsWith(file, ".html");
  };
  const auto a_files = ListFiles(original);
  const auto b_files = ListFiles(reproduced);
  const std::set<std::string> b_set(b_files.begin(), b_files.end());
  const std::set<std::string> a_set(a_files.begin(), a_files.end());

  // Strings naming the reproduction's own folder compare equal to those naming the original's.
  std::vector<std::pair<std::string, std::string>> replacements = {
      {fs::absolute(reproduced).lexically_normal().string(), fs::absolute(original).lexically_normal().string()},
      {reproduced.string(), original.string()}};

  RunComparison result;
  for (const auto& file : a_files) {
    if (skipped(file)) continue;
    if (!compared(file)) {
      result.not_compared.push_back(file);
      continue;
    }
    if (!b_set.count(file)) {
      result.missing.push_back(file);
      continue;
    }
    FileComparison fc;
    fc.file = file;
    if (EndsWith(file, ".csv")) {
      fc.differences = CompareTables(ReadCsvFile(original / file), ReadCsvFile(reproduced / file),
                                     options.max_differences_per_file, &fc.unlisted_differences);
    } else if (EndsWith(file, ".html")) {
      fc.differences = CompareTextLines(ReadText(original / file), ReadText(reproduced / file),
                                        options.max_differences_per_file, &fc.unlisted_differences);
    } else {
      auto all = CompareJson(ReadJsonFile(original / file), ReadJsonFile(reproduced / file), options, "", replacements);
      if (all.size() > options.max_differences_per_file) {
        fc.unlisted_differences = all.size() - options.max_differences_per_file;
        all.resize(options.max_differences_per_file);
      }
      fc.differences = std::move(all);
    }
    result.files.push_back(std::move(fc));
  }
  for (const auto& file : b_files)
    if (!skipped(file) && compared(file) && !a_set.count(file)) result.extra.push_back(file);
  return result;
}

}  // namespace pneushield
