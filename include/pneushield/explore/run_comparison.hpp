#pragma once
// Comparison of two output folders of the same experiment (`pneushield reproduce`): every CSV table
// cell by cell, exactly (numbers are written shortest-round-trip, so equal doubles print equally and
// re-read bit for bit; NaN equals NaN), and every JSON output leaf by leaf, numbers within
// json_relative_tolerance (0 by default: the runs are deterministic). Execution facts that differ
// from run to run by nature are skipped: the keys in skipped_keys at any depth (timings, host,
// thread count) and keys with a suffix in skipped_key_suffixes ("search_wall_time_s") and the files in skipped_files (provenance, the explore journal whose line order
// follows the thread schedule, the comparison's own report). Strings equal up to the folder name
// (a path that mentions the run's own folder) compare equal. HTML pages (report.html) compare line by
// line, exactly: the page leaves out what changes from run to run. Other files (SVG plots) are listed as
// not compared.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pneushield/report/output.hpp"

namespace pneushield {

struct RunComparisonOptions {
  std::vector<std::string> skipped_keys = {"execution", "timing",   "wall_time_s", "duration_s",
                                           "elapsed_s", "started",  "finished",    "host",
                                           "seconds",   "rate_per_s", "points_per_second", "threads"};
  // Keys ending like these are skipped too (e.g. "search_wall_time_s").
  std::vector<std::string> skipped_key_suffixes = {"wall_time_s", "cpu_time_s", "elapsed_s", "duration_s"};
  std::vector<std::string> skipped_files = {"provenance.json", "journal.csv", "reproduce.json"};
  double json_relative_tolerance = 0.0;
  std::size_t max_differences_per_file = 20;  // further differences are counted, not listed
};

struct FileComparison {
  std::string file;  // relative to the folder, '/' separated
  std::vector<std::string> differences;  // empty when equal
  std::size_t unlisted_differences = 0;
  bool equal() const { return differences.empty(); }
};

struct RunComparison {
  std::vector<FileComparison> files;        // compared files (CSV, JSON, HTML), sorted by name
  std::vector<std::string> missing;         // CSV/JSON/HTML outputs of the original the reproduction lacks
  std::vector<std::string> extra;           // CSV/JSON/HTML outputs only the reproduction has
  std::vector<std::string> not_compared;    // other files of the original (plots)
  bool equal() const;
  // Human-readable: one line per difference, then a verdict line.
  std::string Report() const;
  nlohmann::json ToJson() const;
};

// Cell-by-cell differences of two tables ("row 3 (index 2), column c: 1.5 vs 1.25"); empty when
// equal. Columns must match by name and order.
std::vector<std::string> CompareTables(const Table& original, const Table& reproduced, std::size_t max_listed,
                                       std::size_t* unlisted = nullptr);

// Line-by-line differences of two texts ("line 12: \"...<td>0.581</td>...\" vs \"...<td>0.582</td>...\"",
// 40 characters either side of the first differing one); empty when equal.
std::vector<std::string> CompareTextLines(const std::string& original, const std::string& reproduced, std::size_t max_listed,
                                          std::size_t* unlisted = nullptr);

// Leaf-by-leaf differences of two JSON values ("best.c_eq[0].index: 12 vs 13"); `path` prefixes the
// messages. path_replacements: pairs (from, to) applied to strings of `reproduced` first.
std::vector<std::string> CompareJson(const nlohmann::json& original, const nlohmann::json& reproduced,
                                     const RunComparisonOptions& options, const std::string& path = "",
                                     const std::vector<std::pair<std::string, std::string>>& path_replacements = {});

// Compares the outputs of two finished runs. InputError when a folder cannot be read or a file
// cannot be parsed.
RunComparison CompareRunFolders(const std::filesystem::path& original, const std::filesystem::path& reproduced,
                                const RunComparisonOptions& options = {});

}  // namespace pneushield
