#pragma once
// report.html: one self-contained page at the root of a run folder, written after the job has written
// its outputs, from those outputs alone (the CSV/JSON files of the kind's contract): the question (the
// config's name, description and kind), the key numbers as tables (a reader per job kind, see
// app/job_kinds.hpp), every figure of the folder inline (<svg> elements, so their text is searchable),
// a relative link to every CSV and JSON file, the resolved config and the provenance.
// No scripts, no external style sheets, fonts or images: the folder can be moved or mailed as it is.
// The page holds nothing that changes from run to run (times, host, thread count, command line: the
// keys `reproduce` skips, explore/run_comparison.hpp), so a reproduction writes the same bytes.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pneushield/report/output.hpp"

namespace pneushield {

constexpr const char* kHtmlReportFile = "report.html";

// A table of display texts; every text is HTML-escaped when rendered.
struct ReportTable {
  std::string id;       // the table's HTML id (unique in the page; tests find tables by it)
  std::string caption;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::string source;   // the run-folder file the numbers come from (linked under the caption); may be empty
};

struct ReportSection {
  std::string title;
  std::vector<std::string> paragraphs;  // plain text
  std::vector<ReportTable> tables;
  std::vector<std::string> figures;     // run-folder .svg files shown here rather than under "Figures"
};

// What a job kind's key-number reader gets: the run folder and its records, already parsed.
struct ReportInputs {
  std::filesystem::path run_dir;
  nlohmann::json config;   // config.resolved.json
  nlohmann::json summary;  // summary.json (null when the run wrote none)
};
using KeyNumbersReader = std::vector<ReportSection> (*)(const ReportInputs&);

// & < > " ' as entities; invalid UTF-8 passes through unchanged (the page is declared UTF-8).
std::string EscapeHtml(const std::string& text);

// Numbers as the report shows them: integers in full ("300", "1803"); 1e4 and above (below 1e9)
// rounded to a whole number ("114075"); otherwise four significant digits by %.4g ("42.19", "0.581",
// "3.555e-07"); NaN and infinities as "nan", "inf", "-inf".
std::string FormatReportNumber(double value);
// A CSV cell: a number by FormatReportNumber, a string as it is (empty stays empty).
std::string ReportCellText(const TableCell& cell);

// Removes, at any depth, the keys `reproduce` skips (times, host, threads; explore/run_comparison.hpp)
// and the given extra keys.
nlohmann::json WithoutExecutionFacts(const nlohmann::json& value, const std::vector<std::string>& extra_keys = {});

// A JSON value flattened to rows (dotted path, value text), scalars only; arrays of scalars joined
// with ", "; at most max_rows rows (then one "…" row).
ReportTable JsonKeyValueTable(const nlohmann::json& value, std::string id, std::string caption, std::string source,
                              std::size_t max_rows = 300);

// A CSV file of the run folder as a report table; columns: (CSV column, heading) pairs (all columns by
// their names when empty); keep: which rows (all when empty). InputError naming the file and the
// missing column otherwise.
using CsvRowFilter = std::function<bool(const Table&, const std::vector<TableCell>&)>;
ReportTable CsvReportTable(const std::filesystem::path& run_dir, const std::string& csv_file, std::string id,
                           std::string caption, const std::vector<std::pair<std::string, std::string>>& columns = {},
                           const CsvRowFilter& keep = {}, std::size_t max_rows = 500);

// An inline <svg> for the page: the XML prolog, doctype and comments before <svg dropped, and every
// id (with its #references) prefixed by id_prefix so that the figures' gnuplot ids do not collide.
std::string InlineSvg(const std::string& svg_text, const std::string& id_prefix);

// The page for the run folder (reads config.resolved.json, summary.json, provenance.json and every
// .svg/.csv/.json under it; hidden entries and the files `reproduce` skips, such as the explore
// journal, left out of the file list). reader may be null (no key numbers).
std::string RenderHtmlReport(const std::filesystem::path& run_dir, const std::string& kind, KeyNumbersReader reader);
// RenderHtmlReport written atomically to run_dir/report.html.
void WriteHtmlReport(const std::filesystem::path& run_dir, const std::string& kind, KeyNumbersReader reader);

}  // namespace pneushield
