// report.html of real runs, loaded in headless Chromium (skipped where it is not installed): the rendered
// tables hold the numbers of the run's CSVs, formatted as the report formats them, in the right rows;
// and `reproduce` compares the page (equal on a reproduction, a changed number reported).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "cli_support.hpp"
#include "pneushield/app/run_context.hpp"
#include "pneushield/config/experiment.hpp"
#include "pneushield/report/html_report.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunCli;
using testing::ScratchDir;

constexpr const char* kChromium = "/usr/bin/chromium";

// The rendered DOM of a local page, or "" (with the reason in *error) when Chromium fails. A fresh
// profile folder per call; nothing is fetched (the page has no external references, and the flags turn
// off Chromium's own background traffic). `timeout` bounds a hung browser.
std::string DumpDom(const fs::path& page, const fs::path& scratch, std::string* error) {
  const fs::path profile = scratch / "chromium-profile";
  fs::create_directories(profile);
  const fs::path out = scratch / "dom.html", err = scratch / "chromium.err";
  std::vector<std::string> args = {"/usr/bin/timeout", "120", kChromium, "--headless", "--no-sandbox", "--disable-gpu",
                                   "--disable-quic", "--no-first-run", "--disable-background-networking",
                                   "--disable-component-update", "--disable-sync", "--user-data-dir=" + profile.string(),
                                   "--dump-dom", "file://" + fs::absolute(page).string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  int status = -1;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) == 0)
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  posix_spawn_file_actions_destroy(&actions);
  const std::string dom = ReadText(out);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || dom.find("</html>") == std::string::npos) {
    *error = "chromium exit status " + std::to_string(status) + ":\n" + ReadText(err);
    return "";
  }
  return dom;
}

// ---- the rendered tables, read back from the DOM -------------------------------------------------

std::string DecodeEntities(const std::string& s) {
  static const std::pair<const char*, const char*> kEntities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&nbsp;", " "}, {"&amp;", "&"}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool matched = false;
    for (const auto& [entity, text] : kEntities) {
      const std::size_t n = std::char_traits<char>::length(entity);
      if (s.compare(i, n, entity) == 0) {
        out += text;
        i += n;
        matched = true;
        break;
      }
    }
    if (!matched) out += s[i++];
  }
  return out;
}

// The text content of an HTML fragment: tags dropped, entities decoded.
std::string TextOf(const std::string& fragment) {
  std::string text;
  bool in_tag = false;
  for (char c : fragment) {
    if (c == '<') in_tag = true;
    else if (c == '>') in_tag = false;
    else if (!in_tag) text += c;
  }
  return DecodeEntities(text);
}

struct DomTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // The cell of the row whose leading cells equal `key`, in the column headed `column`; nullptr when
  // there is no such row or column (exactly one row must match).
  const std::string* Cell(const std::vector<std::string>& key, const std::string& column) const {
    const auto c = std::find(header.begin(), header.end(), column);
    if (c == header.end()) return nullptr;
    const std::string* found = nullptr;
    for (const auto& row : rows) {
      if (row.size() != header.size() || !std::equal(key.begin(), key.end(), row.begin())) continue;
      if (found) return nullptr;
      found = &row[static_cast<std::size_t>(c - header.begin())];
    }
    return found;
  }
};

// The table with that id in Chromium's serialization of the DOM; cells of <th> make the header.
DomTable FindTable(const std::string& dom, const std::string& id) {
  DomTable t;
  const std::size_t start = dom.find("<table id=\"" + id + "\"");
  if (start == std::string::npos) return t;
  const std::size_t end = dom.find("</table>", start);
  const std::string table = dom.substr(start, end - start);
  for (std::size_t tr = table.find("<tr"); tr != std::string::npos; tr = table.find("<tr", tr + 3)) {
    const std::string row = table.substr(tr, table.find("</tr>", tr) - tr);
    std::vector<std::string> cells;
    bool header = false;
    for (std::size_t cell = row.find("<t", 3); cell != std::string::npos; cell = row.find("<t", cell + 2)) {
      const char kind = row[cell + 2];
      if (kind != 'd' && kind != 'h') continue;
      header = kind == 'h';
      const std::size_t open_end = row.find('>', cell) + 1;
      const std::size_t close = row.find(kind == 'd' ? "</td>" : "</th>", open_end);
      cells.push_back(TextOf(row.substr(open_end, close - open_end)));
    }
    if (header) t.header = cells;
    else t.rows.push_back(cells);
  }
  return t;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

std::vector<std::string> FilesUnder(const fs::path& dir, const std::string& extension) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == extension) files.push_back(e.path().lexically_relative(dir).generic_string());
  return files;
}

double Number(const TableCell& cell) { return std::get<double>(cell); }
std::string Text(const TableCell& cell) {
  return std::holds_alternative<std::string>(cell) ? std::get<std::string>(cell) : FormatNumber(std::get<double>(cell));
}

// ---- the runs ------------------------------------------------------------------------------------

// Six frequencies, four of them in the report's 0.5-3 Hz band; plots on (inline figures), a name that
// needs escaping.
nlohmann::json CharacterizeConfig() {
  return {{"kind", "characterize"},
          {"name", "report <check> & \"co\""},
          {"description", "Does the windshield's K' stay below 1e6 N/m? <b>not bold</b>"},
          {"windshield", {{"subunit_count", 1}}},
          {"excitation", {{"frequencies_Hz", {0.25, 0.5, 1.0, 2.0, 3.0, 5.0}}, {"amplitudes_m", {0.001}}}},
          {"solver", {{"samples_per_period", 256}}},
          {"output", {{"plots", true}}}};
}

// Two variants of the small train of vehicle_cli_test (one speed each... two here), eigen analysis for
// the critical speed, a short time domain for the 5-s RMS.
nlohmann::json VehicleConfig() {
  return {{"kind", "vehicle"},
          {"name", "tiny train"},
          {"description", "Which variant rides better in the motor car?"},
          {"vehicle", {{"intercar", {{"element", "none"}}}}},
          {"analysis",
           {{"speeds_km_h", {250, 300}},
            {"eigen", {{"enabled", true}, {"critical_speed_max_km_h", 400}}},
            {"frequency_domain", {{"enabled", true}, {"df_Hz", 0.05}}},
            {"time_domain", {{"enabled", true}, {"duration_s", 5}, {"warmup_s", 1}, {"sample_rate_Hz", 100}}}}},
          {"variants",
           {{{"label", "TW"}, {"set", {{"vehicle.intercar.element", "none"}}}},
            {{"label", "TW <seed 2>"}, {"set", {{"vehicle.track.seed", 2}}}}}},
          {"output", {{"plots", false}}}};
}

class ReportCli : public ::testing::Test {
 protected:
  fs::path Run(const nlohmann::json& config, const std::string& name) {
    const fs::path file = scratch_ / (name + ".json");
    testing::WriteText(file, config.dump(2));
    const fs::path out = scratch_ / name;
    const auto r = RunCli({"run", file.string(), "--out", out.string(), "--threads", "2"});
    EXPECT_EQ(r.exit_code, 0) << r.Describe();
    EXPECT_TRUE(fs::exists(out / kHtmlReportFile));
    return out;
  }
  std::string Dom(const fs::path& run) {
    if (!fs::exists(kChromium)) return "";
    std::string error;
    const std::string dom = DumpDom(run / kHtmlReportFile, scratch_.path(), &error);
    EXPECT_FALSE(dom.empty()) << error;
    return dom;
  }
  ScratchDir scratch_;
};

TEST_F(ReportCli, CharacterizeReportShowsTheCsvNumbersInChromium) {
  const fs::path run = Run(CharacterizeConfig(), "characterize");
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is not installed (Debian package chromium)";
  const std::string dom = Dom(run);
  ASSERT_FALSE(dom.empty());
  // The question, rendered as text (escaped in the page, so no <check> or <b> element in the DOM).
  EXPECT_NE(TextOf(dom).find("report <check> & \"co\""), std::string::npos);
  EXPECT_EQ(dom.find("<check>"), std::string::npos);
  EXPECT_EQ(dom.find("<b>not bold"), std::string::npos);
  EXPECT_NE(TextOf(dom).find("Does the windshield's K' stay below 1e6 N/m? <b>not bold</b>"), std::string::npos);
  EXPECT_EQ(dom.find("<script"), std::string::npos);

  const Table csv = ReadCsvFile(run / "characteristics.csv");
  const DomTable t = FindTable(dom, "characteristics");
  ASSERT_FALSE(t.header.empty()) << "no table #characteristics";
  std::size_t in_band = 0;
  for (const auto& row : csv.rows) {
    const double f = Number(row[csv.ColumnIndex("frequency_Hz")]);
    const std::vector<std::string> key = {FormatReportNumber(f)};
    if (f < 0.5 || f > 3.0) {
      EXPECT_EQ(t.Cell(key, "K' (k_storage_N_per_m)"), nullptr) << f << " Hz is outside the band";
      continue;
    }
    ++in_band;
    const std::string* k = t.Cell(key, "K' (k_storage_N_per_m)");
    const std::string* c = t.Cell(key, "C_eq (c_eq_Ns_per_m)");
    ASSERT_TRUE(k && c) << "no row for " << f << " Hz";
    EXPECT_EQ(*k, FormatReportNumber(Number(row[csv.ColumnIndex("k_storage_N_per_m")]))) << f << " Hz";
    EXPECT_EQ(*c, FormatReportNumber(Number(row[csv.ColumnIndex("c_eq_Ns_per_m")]))) << f << " Hz";
  }
  EXPECT_EQ(in_band, 4u);
  EXPECT_EQ(t.rows.size(), in_band);

  // Every figure of the folder is an <svg> element of the page; every CSV is linked.
  const auto svgs = FilesUnder(run, ".svg");
  EXPECT_FALSE(svgs.empty());
  EXPECT_EQ(Count(dom, "<svg"), svgs.size());
  for (const auto& csv_file : FilesUnder(run, ".csv"))
    EXPECT_NE(dom.find("href=\"" + csv_file + "\""), std::string::npos) << csv_file;
}

TEST_F(ReportCli, VehicleReportShowsTheMotorCarAndEveryCarInChromium) {
  const nlohmann::json config = VehicleConfig();
  const fs::path run = Run(config, "vehicle");
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is not installed (Debian package chromium)";
  const std::string dom = Dom(run);
  ASSERT_FALSE(dom.empty());
  const nlohmann::json summary = ReadJsonFile(run / "summary.json");
  const nlohmann::json resolved = ReadJsonFile(run / "config.resolved.json");
  // The motor car by its type in the config; its label from the summary's car list (same order).
  const std::vector<std::string> types = resolved["vehicle"]["cars"];
  const std::vector<std::string> cars = summary["cars"];
  ASSERT_EQ(types.size(), cars.size());
  const std::string motor = cars[static_cast<std::size_t>(std::find(types.begin(), types.end(), "M") - types.begin())];

  const DomTable motor_table = FindTable(dom, "motor-car");
  const DomTable critical = FindTable(dom, "critical-speeds");
  ASSERT_FALSE(motor_table.header.empty());
  ASSERT_FALSE(critical.header.empty());
  std::size_t checked = 0;
  for (const auto& variant : summary["variants"]) {
    const std::string label = variant["label"], folder = variant["folder"];
    const DomTable every = FindTable(dom, "ride-" + Slug(label));
    ASSERT_FALSE(every.header.empty()) << label;
    EXPECT_EQ(every.rows.size(), cars.size() * config["analysis"]["speeds_km_h"].size()) << label;
    // W at the car centres, from sperling.csv.
    const Table sperling = ReadCsvFile(run / (folder + "sperling.csv"));
    for (const auto& row : sperling.rows) {
      if (Text(row[sperling.ColumnIndex("position")]) != "centre") continue;
      const std::string method = Text(row[sperling.ColumnIndex("method")]);
      if (method == "time_domain_mean") continue;  // in the file, not in the report
      const std::string car = Text(row[sperling.ColumnIndex("car")]);
      const std::string speed = FormatReportNumber(Number(row[sperling.ColumnIndex("speed_km_h")]));
      const std::string column = Text(row[sperling.ColumnIndex("direction")]) + " W (" +
                                 (method == "frequency_domain" ? "frequency domain" : "time domain, max of 5-s windows") + ")";
      const std::string expected = FormatReportNumber(Number(row[sperling.ColumnIndex("W")]));
      const std::string* cell = every.Cell({speed, car}, column);
      ASSERT_TRUE(cell) << label << " " << speed << " " << car << " " << column;
      EXPECT_EQ(*cell, expected) << label << " " << speed << " " << car << " " << column;
      if (car == motor) {
        const std::string* m = motor_table.Cell({label, speed, car}, column);
        ASSERT_TRUE(m) << label << " " << speed << " " << column;
        EXPECT_EQ(*m, expected);
        ++checked;
      }
    }
    // The 5-s RMS of the floor accelerations, from rms.csv.
    const Table rms = ReadCsvFile(run / (folder + "rms.csv"));
    for (const auto& row : rms.rows) {
      const std::string q = Text(row[rms.ColumnIndex("quantity")]);
      if ((q != "ay" && q != "az") || Text(row[rms.ColumnIndex("method")]) != "time_domain_max_5s") continue;
      const std::string car = Text(row[rms.ColumnIndex("car")]);
      const std::string speed = FormatReportNumber(Number(row[rms.ColumnIndex("speed_km_h")]));
      const std::string column = "RMS " + q + ", max of 5-s windows [m/s^2]";
      const std::string* cell = every.Cell({speed, car}, column);
      ASSERT_TRUE(cell) << label << " " << speed << " " << car << " " << column;
      EXPECT_EQ(*cell, FormatReportNumber(Number(row[rms.ColumnIndex("value")])));
      if (car == motor) {
        const std::string* m = motor_table.Cell({label, speed, car}, column);
        ASSERT_TRUE(m);
        EXPECT_EQ(*m, *cell);
        ++checked;
      }
    }
    // The critical speed, from least_damped.csv (the same value on every row; empty when stable up to
    // the scan's end).
    const Table least = ReadCsvFile(run / (folder + "least_damped.csv"));
    ASSERT_FALSE(least.rows.empty());
    const TableCell& crit = least.rows[0][least.ColumnIndex("critical_speed_km_h")];
    const std::string* shown = critical.Cell({label}, "linear critical speed (eigen analysis) [km/h]");
    ASSERT_TRUE(shown) << label;
    EXPECT_EQ(*shown, std::holds_alternative<double>(crit) ? FormatReportNumber(Number(crit)) : "none up to 400") << label;
  }
  // Per variant and speed: lateral and vertical W by two methods, two RMS values.
  EXPECT_EQ(checked, summary["variants"].size() * 2 * (4 + 2));
}

// A reproduction writes the same report.html; a number changed in the original's page is reported.
TEST_F(ReportCli, ReproduceComparesTheReport) {
  const fs::path run = Run(CharacterizeConfig(), "characterize");
  auto r = RunCli({"reproduce", run.string(), "--out", (scratch_ / "again").string()});
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(ReadText(scratch_ / "again" / kHtmlReportFile), ReadText(run / kHtmlReportFile));
  const nlohmann::json record = ReadJsonFile(scratch_ / "again" / "reproduce.json");
  bool compared = false;
  for (const auto& f : record["files"]) compared = compared || (f["file"] == kHtmlReportFile && f["equal"] == true);
  EXPECT_TRUE(compared) << record.dump(2);

  // Change the first K' of the original's page by one in its last digit.
  const Table csv = ReadCsvFile(run / "characteristics.csv");
  const std::string k = FormatReportNumber(Number(csv.rows[1][csv.ColumnIndex("k_storage_N_per_m")]));
  std::string page = ReadText(run / kHtmlReportFile);
  const std::size_t pos = page.find("<td>" + k + "</td>");
  ASSERT_NE(pos, std::string::npos) << k;
  std::string changed = k;
  changed.back() = changed.back() == '9' ? '8' : static_cast<char>(changed.back() + 1);
  page.replace(pos + 4, k.size(), changed);
  testing::WriteText(run / kHtmlReportFile, page);
  r = RunCli({"reproduce", run.string(), "--out", (scratch_ / "again2").string()});
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_NE(r.out.find("report.html: line "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("<td>" + changed + "</td>"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("NOT reproduced: 1 of"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace pneushield
