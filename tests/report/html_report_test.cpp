// report.html without a browser: escaping of user text, every figure inline (ids kept apart), no
// scripts or external references, a link to every CSV, nothing that changes from run to run, and the
// number format the browser test relies on.
#include "pneushield/report/html_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pneushield/core/error.hpp"

#include "cli/cli_support.hpp"

namespace pneushield {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::ScratchDir;
using testing::WriteText;

// A gnuplot-like SVG: prolog, ids, references by href and url(#).
std::string Svg(const std::string& title) {
  return "<?xml version=\"1.0\" encoding=\"utf-8\"  standalone=\"no\"?>\n"
         "<svg \n viewBox=\"0 0 600 480\"\n xmlns=\"http://www.w3.org/2000/svg\"\n"
         " xmlns:xlink=\"http://www.w3.org/1999/xlink\"\n>\n<title>Gnuplot</title>\n"
         "<g id=\"gnuplot_canvas\">\n<defs>\n\t<path id='gpPt1' d='M-1,0 h2'/>\n"
         "\t<filter id='textbox'><feFlood flood-color='white'/></filter>\n</defs>\n"
         "<use xlink:href='#gpPt1' x='10' y='10'/>\n<text filter='url(#textbox)'>" +
         title + "</text>\n</g>\n</svg>\n\n";
}

// Counts non-overlapping occurrences.
std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

constexpr const char* kHostileName = "run <script>alert(1)</script> & \"q\"";

// The reader of a made-up kind: one table from a CSV whose cells need escaping.
std::vector<ReportSection> TestReader(const ReportInputs& in) {
  ReportSection s;
  s.title = "Key <numbers>";
  s.paragraphs.push_back("about " + in.config.value("name", std::string()));
  s.tables.push_back(CsvReportTable(in.run_dir, "a.csv", "key", "From a.csv", {{"label", "label"}, {"value", "value [N]"}}));
  s.figures.push_back("sub/plots/residuals.svg");
  return {s};
}

class HtmlReport : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "plots");
    fs::create_directories(dir_ / "sub/plots");
    fs::create_directories(dir_ / ".staging/plots");
    nlohmann::json config = {{"kind", "characterize"}, {"name", kHostileName}, {"description", "<b>bold</b> claim"}};
    WriteText(dir_ / "config.resolved.json", config.dump(2));
    WriteText(dir_ / "summary.json", nlohmann::json{{"status", "ok"}, {"wall_time_s", 1.5}}.dump());
    WriteText(dir_ / "provenance.json",
              nlohmann::json{{"config_sha256", "abc123"}, {"host", {{"name", "build-host-7"}}},
                             {"started", "2024-05-01T12:34:56.789Z"}, {"duration_s", 0.25}, {"command", "run"},
                             {"arguments", {"/usr/bin/pneushield", "run", "/home/someone/c.json"}}, {"threads", 2}}
                  .dump());
    Table a;
    a.columns = {"label", "value"};
    a.AddRow({std::string("<i>x</i> & y"), 114074.85120083632});
    a.AddRow({std::string("plain"), 0.5809985013734352});
    WriteText(dir_ / "a.csv", FormatCsv(a));
    WriteText(dir_ / "sub/b c.csv", FormatCsv(a));
    WriteText(dir_ / "plots/first.svg", Svg("first figure"));
    WriteText(dir_ / "sub/plots/residuals.svg", Svg("residuals &amp; more"));
    WriteText(dir_ / ".staging/plots/hidden.svg", Svg("hidden"));
    WriteText(dir_ / ".staging/hidden.csv", FormatCsv(a));
  }
  ScratchDir scratch_;
  fs::path dir_ = scratch_ / "run";
};

TEST_F(HtmlReport, EscapesEveryTextFromUserData) {
  const std::string html = RenderHtmlReport(dir_, "characterize", &TestReader);
  EXPECT_EQ(Count(Lower(html), "<script"), 0u);
  EXPECT_NE(html.find("run &lt;script&gt;alert(1)&lt;/script&gt; &amp; &quot;q&quot;"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;bold&lt;/b&gt; claim"), std::string::npos);
  EXPECT_EQ(html.find("<b>bold"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;i&gt;x&lt;/i&gt; &amp; y</td><td>114075</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>plain</td><td>0.581</td>"), std::string::npos);
  EXPECT_NE(html.find("<h2>Key &lt;numbers&gt;</h2>"), std::string::npos);
  EXPECT_NE(html.find("<th>value [N]</th>"), std::string::npos);
  // The resolved config in its <pre>, escaped too.
  EXPECT_NE(html.find("&quot;name&quot;: &quot;run &lt;script&gt;"), std::string::npos);
}

TEST_F(HtmlReport, InlinesEverySvgWithItsOwnIdsAndNoProlog) {
  const std::string html = RenderHtmlReport(dir_, "characterize", &TestReader);
  EXPECT_EQ(Count(html, "<svg"), 2u);  // the hidden staging folder's figure is not a figure of the run
  EXPECT_EQ(Count(html, "</svg>"), 2u);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_EQ(html.find("hidden"), std::string::npos);
  // The section's own figure comes first (figure 1), the rest under "Figures".
  EXPECT_LT(html.find("residuals &amp; more"), html.find("first figure"));
  for (const char* id : {"id='f1-gpPt1'", "xlink:href='#f1-gpPt1'", "url(#f1-textbox)", "id=\"f1-gnuplot_canvas\"",
                         "id='f2-gpPt1'", "xlink:href='#f2-gpPt1'", "url(#f2-textbox)"})
    EXPECT_NE(html.find(id), std::string::npos) << id;
  EXPECT_EQ(html.find("id='gpPt1'"), std::string::npos);
  EXPECT_NE(html.find("<figcaption>Figure 1. sub: residuals (<a href=\"sub/plots/residuals.svg\">"), std::string::npos);
  EXPECT_NE(html.find("Figure 2. first"), std::string::npos);
}

TEST_F(HtmlReport, ReferencesNothingOutsideThePage) {
  std::string html = RenderHtmlReport(dir_, "characterize", &TestReader);
  // The inline SVGs' namespace declarations are names, not fetched; nothing else may point outside.
  for (const std::string ns : {"xmlns=\"http://www.w3.org/2000/svg\"", "xmlns:xlink=\"http://www.w3.org/1999/xlink\""})
    for (std::size_t pos = html.find(ns); pos != std::string::npos; pos = html.find(ns)) html.erase(pos, ns.size());
  EXPECT_EQ(Count(html, "http://"), 0u);
  EXPECT_EQ(Count(html, "https://"), 0u);
  EXPECT_EQ(Count(Lower(html), "<link"), 0u);
  EXPECT_EQ(Count(Lower(html), "<img"), 0u);
  EXPECT_EQ(Count(Lower(html), "@import"), 0u);
  EXPECT_EQ(Count(Lower(html), "url("), 2u);  // the two figures' filter references, both "url(#...)"
  EXPECT_EQ(Count(Lower(html), "url(#"), 2u);
}

TEST_F(HtmlReport, LinksEveryCsvRelatively) {
  const std::string html = RenderHtmlReport(dir_, "characterize", &TestReader);
  EXPECT_NE(html.find("<a href=\"a.csv\">a.csv</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"sub/b%20c.csv\">sub/b c.csv</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"config.resolved.json\">"), std::string::npos);
  EXPECT_EQ(html.find("hidden.csv"), std::string::npos);
  EXPECT_EQ(html.find(dir_.string()), std::string::npos);  // no absolute path of the folder
}

TEST_F(HtmlReport, LeavesOutWhatChangesFromRunToRun) {
  const std::string html = RenderHtmlReport(dir_, "characterize", &TestReader);
  EXPECT_NE(html.find("abc123"), std::string::npos);  // the config hash stays
  for (const char* gone : {"build-host-7", "2024-05-01", "duration_s", "/home/someone", "wall_time_s", "threads&quot;"})
    EXPECT_EQ(html.find(gone), std::string::npos) << gone;
  // Rendering twice gives the same bytes.
  EXPECT_EQ(RenderHtmlReport(dir_, "characterize", &TestReader), html);
}

TEST_F(HtmlReport, IsWrittenAtomicallyAndNamesAMissingColumn) {
  WriteHtmlReport(dir_, "characterize", &TestReader);
  EXPECT_EQ(ReadText(dir_ / "report.html"), RenderHtmlReport(dir_, "characterize", &TestReader));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_TRUE(entry.path().filename() == ".staging" || entry.path().filename().string()[0] != '.') << entry.path();
  try {
    (void)CsvReportTable(dir_, "a.csv", "t", "", {{"no_such", "x"}});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.csv: no column 'no_such' (columns: label, value)"), std::string::npos) << e.what();
  }
}

TEST(FormatReportNumber, IntegersWholeLargeRoundedElseFourSignificantDigits) {
  EXPECT_EQ(FormatReportNumber(300.0), "300");
  EXPECT_EQ(FormatReportNumber(1803.0), "1803");
  EXPECT_EQ(FormatReportNumber(114074.85120083632), "114075");
  EXPECT_EQ(FormatReportNumber(-2452352.996418086), "-2452353");
  EXPECT_EQ(FormatReportNumber(9999.7), "10000");
  EXPECT_EQ(FormatReportNumber(42.193450838606106), "42.19");
  EXPECT_EQ(FormatReportNumber(0.5809985013734352), "0.581");
  EXPECT_EQ(FormatReportNumber(3.5545605493091876e-07), "3.555e-07");
  EXPECT_EQ(FormatReportNumber(2.5e12), "2500000000000");
  EXPECT_EQ(FormatReportNumber(2.55e15), "2.55e+15");
  EXPECT_EQ(FormatReportNumber(-0.0), "0");
  EXPECT_EQ(FormatReportNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(FormatReportNumber(-INFINITY), "-inf");
}

TEST(EscapeHtml, EscapesTheFiveSpecialCharacters) {
  EXPECT_EQ(EscapeHtml("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(EscapeHtml("K′ ± 5 %"), "K′ ± 5 %");
}

TEST(WithoutExecutionFacts, DropsTheKeysReproduceSkipsAtAnyDepth) {
  const nlohmann::json in = {{"a", 1}, {"host", "h"}, {"nested", {{"search_wall_time_s", 2.0}, {"keep", {1, 2}}}},
                             {"list", {{{"threads", 4}, {"x", 1}}}}};
  const nlohmann::json expected = {{"a", 1}, {"nested", {{"keep", {1, 2}}}}, {"list", {{{"x", 1}}}}};
  EXPECT_EQ(WithoutExecutionFacts(in), expected);
  EXPECT_EQ(WithoutExecutionFacts(in, {"a"}).contains("a"), false);
}

}  // namespace
}  // namespace pneushield
