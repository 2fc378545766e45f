#include "pneushield/report/plot.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "pneushield/config/parameter_names.hpp"

namespace pneushield {
namespace {
namespace fs = std::filesystem;

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pneushield_plot_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ::unsetenv("PNEUSHIELD_GNUPLOT");
  }
  void TearDown() override {
    ::unsetenv("PNEUSHIELD_GNUPLOT");
    fs::remove_all(dir_);
  }

  static bool HaveGnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  static std::string ReadAll(const fs::path& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  static PlotSpec Sample() {
    PlotSpec spec;
    // Quotes, backquotes and macros in text must neither break the script nor run commands.
    spec.title = "Loop at 1 Hz: K' `touch injected` @x";
    spec.x_label = "displacement [mm]";
    spec.y_label = "F_{damper} [N]";
    for (int cycle = 0; cycle < 3; ++cycle) {
      PlotSeries raw;
      raw.faint = true;
      for (int i = 0; i <= 50; ++i) {
        raw.x.push_back(std::sin(0.1256 * i));
        raw.y.push_back(std::cos(0.1256 * i) + 0.05 * cycle);
      }
      spec.series.push_back(raw);
    }
    PlotSeries mean;
    mean.title = "mean_cycle's \"fit\"";
    mean.x = {-1, 0, 1};
    mean.y = {0.5, 1, 0.5};
    mean.style = PlotSeries::Style::kLinesPoints;
    spec.series.push_back(mean);
    PlotSeries gap;
    gap.title = "with gap";
    gap.x = {-1, 0, 1};
    gap.y = {0.1, std::nan(""), 0.3};
    gap.style = PlotSeries::Style::kPoints;
    gap.style_index = 3;
    spec.series.push_back(gap);
    return spec;
  }

  fs::path dir_;
};

TEST_F(PlotTest, RendersSvg) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path svg = dir_ / "loop.svg";
  const auto warning = RenderPlot(Sample(), svg);
  ASSERT_FALSE(warning) << *warning;
  const std::string text = ReadAll(svg);
  EXPECT_EQ(text.rfind("<?xml", 0), 0u);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  const auto close = text.rfind("</svg>");
  ASSERT_NE(close, std::string::npos);
  EXPECT_EQ(text.find_first_not_of(" \n", close + 6), std::string::npos);  // nothing after the root
  EXPECT_NE(text.find("displacement [mm]"), std::string::npos);
  EXPECT_EQ(Listing(), std::vector<std::string>{"loop.svg"});  // no temp or .dat files
  EXPECT_FALSE(fs::exists("injected"));
  EXPECT_FALSE(fs::exists(dir_ / "injected"));

  // Re-rendering replaces the file.
  PlotSpec log = Sample();
  log.log_x = false;
  log.log_y = true;
  for (auto& s : log.series) {
    for (auto& y : s.y) y += 2;
  }
  ASSERT_FALSE(RenderPlot(log, svg));
  EXPECT_EQ(Listing(), std::vector<std::string>{"loop.svg"});
}

TEST_F(PlotTest, RendersHeatmapAndPanels) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  HeatmapSpec map;
  map.title = "loss factor";
  map.x_label = "f [Hz]";
  map.y_label = "amplitude [mm]";
  map.z_label = "eta";
  map.log_x = true;
  for (int i = 1; i <= 10; ++i) {
    for (int j = 1; j <= 8; ++j) {
      map.x.push_back(0.1 * i);
      map.y.push_back(j);
      map.z.push_back(std::sin(i * j * 0.1));
    }
  }
  const auto heat_warning = RenderHeatmap(map, dir_ / "map.svg");
  ASSERT_FALSE(heat_warning) << *heat_warning;
  EXPECT_NE(ReadAll(dir_ / "map.svg").find("<svg"), std::string::npos);

  PlotSpec k, c;
  k.y_label = "K' [N/m]";
  c.y_label = "C_{eq} [N s/m]";
  k.x_label = c.x_label = "f [Hz]";
  k.log_x = c.log_x = true;
  k.series.push_back({"K'", {0.1, 1, 10}, {100, 150, 400}});
  c.series.push_back({"C_eq", {0.1, 1, 10}, {40, 30, 12}});
  const auto panel_warning = RenderPanels({k, c}, "Dynamic properties", dir_ / "panels.svg");
  ASSERT_FALSE(panel_warning) << *panel_warning;
  EXPECT_NE(ReadAll(dir_ / "panels.svg").find("<svg"), std::string::npos);
  EXPECT_EQ(Listing(), (std::vector<std::string>{"map.svg", "panels.svg"}));
}

TEST_F(PlotTest, MissingGnuplotWarns) {
  ::setenv("PNEUSHIELD_GNUPLOT", "/nonexistent/gnuplot-missing", 1);
  std::optional<std::string> warning;
  ASSERT_NO_THROW(warning = RenderPlot(Sample(), dir_ / "loop.svg"));
  ASSERT_TRUE(warning);
  EXPECT_EQ(*warning, "gnuplot not found: plot loop.svg skipped");
  ::setenv("PNEUSHIELD_GNUPLOT", "pneushield-no-such-program", 1);  // PATH search
  EXPECT_TRUE(RenderPanels({Sample()}, "t", dir_ / "p.svg"));
  EXPECT_TRUE(Listing().empty());
}

TEST_F(PlotTest, FailingGnuplotWarnsWithStderr) {
  // A stand-in that reads its first command and dies with an error message.
  const fs::path fake = dir_ / "fake-gnuplot";
  {
    std::ofstream out(fake);
    out << "#!/bin/sh\nread command\necho 'line 3: unrecognized plot type' >&2\nexit 1\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("PNEUSHIELD_GNUPLOT", fake.c_str(), 1);
  const auto warning = RenderPlot(Sample(), dir_ / "loop.svg");
  ASSERT_TRUE(warning);
  EXPECT_NE(warning->find("unrecognized plot type"), std::string::npos) << *warning;
  EXPECT_EQ(Listing(), std::vector<std::string>{"fake-gnuplot"});
}

TEST_F(PlotTest, GnuplotThatIgnoresInputDoesNotKillUs) {
  // Exits without reading its stdin: writing the script must not raise SIGPIPE.
  const fs::path fake = dir_ / "fake-gnuplot";
  {
    std::ofstream out(fake);
    out << "#!/bin/sh\necho 'crashed' >&2\nexit 3\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("PNEUSHIELD_GNUPLOT", fake.c_str(), 1);
  PlotSpec big = Sample();
  big.series[0].x.assign(500000, 1.0);
  big.series[0].y.assign(500000, 2.0);
  const auto warning = RenderPlot(big, dir_ / "big.svg");
  ASSERT_TRUE(warning);
  EXPECT_NE(warning->find("crashed"), std::string::npos) << *warning;
}

// Lines of `script` that start with `prefix`.
std::vector<std::string> LinesStartingWith(const std::string& script, const std::string& prefix) {
  std::vector<std::string> lines;
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) lines.push_back(line);
  return lines;
}

TEST_F(PlotTest, UserTextIsLiteral) {
  // An experiment name in a title, a parameter key as a label: enhanced text would lower the letters
  // after each underscore and raise those after a caret.
  PlotSpec spec = Sample();
  spec.title = "Design search: design_replace_intercar_damper";
  spec.x_label = "aux_volume_m3";
  spec.y_label = "x^2 {a}";
  const auto script = PlotScript(spec, dir_ / "p.svg");
  ASSERT_TRUE(script);
  EXPECT_NE(script->find("set title 'Design search: design_replace_intercar_damper' noenhanced\n"), std::string::npos);
  EXPECT_NE(script->find("set xlabel 'aux_volume_m3' noenhanced\n"), std::string::npos);
  EXPECT_NE(script->find("set ylabel 'x^2 {a}' noenhanced\n"), std::string::npos);
  EXPECT_NE(script->find("title 'mean_cycle''s \"fit\"' noenhanced"), std::string::npos);

  const auto panels = PanelsScript({spec}, "Dynamic characteristics: run_1", dir_ / "p.svg");
  ASSERT_TRUE(panels);
  ASSERT_EQ(LinesStartingWith(*panels, "set multiplot").size(), 1u);
  EXPECT_NE(LinesStartingWith(*panels, "set multiplot")[0].find("title 'Dynamic characteristics: run_1' noenhanced"),
            std::string::npos);
  HeatmapSpec map;
  map.title = "t_1";
  map.z_label = "z_label";
  map.x = map.y = map.z = {1.0};
  const auto heat = HeatmapScript(map, dir_ / "m.svg");
  ASSERT_TRUE(heat);
  EXPECT_NE(heat->find("set cblabel 'z_label' noenhanced\n"), std::string::npos);
  // Every text command of every script is literal.
  for (const std::string* text : {&*script, &*panels, &*heat})
    for (const char* command : {"set title", "set xlabel", "set ylabel", "set cblabel", "set key"})
      for (const auto& line : LinesStartingWith(*text, command))
        EXPECT_NE(line.find("noenhanced"), std::string::npos) << line;

  // gnuplot itself: literal text is one run of characters in the SVG, markup would split it.
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  ASSERT_FALSE(RenderPanels({spec}, "Dynamic characteristics: run_1", dir_ / "p.svg"));
  const std::string svg = ReadAll(dir_ / "p.svg");
  EXPECT_NE(svg.find("Design search: design_replace_intercar_damper"), std::string::npos);
  EXPECT_NE(svg.find("aux_volume_m3"), std::string::npos);
  EXPECT_NE(svg.find("Dynamic characteristics: run_1"), std::string::npos);
}

TEST_F(PlotTest, TenCurvesHaveTenStyles) {
  // Ten subunit counts plus the target, as in the design plot; once numbered by the caller, once
  // by the plot. The palette has seven colours.
  for (bool numbered : {true, false}) {
    PlotSpec spec;
    for (int n = 0; n <= 10; ++n) {
      PlotSeries s{n == 0 ? "target" : std::to_string(n) + " subunits", {1, 2}, {3, 4},
                   n == 0 ? PlotSeries::Style::kPoints : PlotSeries::Style::kLines};
      if (numbered) s.style_index = n;
      spec.series.push_back(s);
    }
    const auto script = PlotScript(spec, dir_ / "p.svg");
    ASSERT_TRUE(script);
    const std::regex element(R"(\$d\d+ using 1:2 with (\w+)( lc rgb '[^']*')( lw [0-9.]+)?( dt \d+)?( pt \d+)?)");
    std::set<std::string> looks;
    int elements = 0;
    for (auto it = std::sregex_iterator(script->begin(), script->end(), element); it != std::sregex_iterator(); ++it) {
      ++elements;
      looks.insert((*it)[1].str() + (*it)[2].str() + (*it)[4].str() + (*it)[5].str());
    }
    EXPECT_EQ(elements, 11);
    EXPECT_EQ(looks.size(), 11u) << *script;
  }
}

TEST_F(PlotTest, GroupedBarsStandSideBySideOverNamedCategories) {
  // Three variants' bars per category: each series shifted by its slot in a group 0.8 wide (-w, 0, +w with
  // w = 0.8/3), boxes w wide, categories named literally on the x axis; on a log axis as the RMS plot uses.
  PlotSpec spec;
  spec.log_y = true;
  spec.x_tick_labels = {{1, "T1 ax"}, {2, "T1 ay"}, {3, "M2_roll"}};
  for (const char* label : {"TW", "DW", "dampers"})
    spec.series.push_back({label, {1, 2, 3}, {0.3, 0.2, 0.01}, PlotSeries::Style::kBars});
  const auto script = PlotScript(spec, dir_ / "bars.svg");
  ASSERT_TRUE(script);
  const std::regex bar(R"(using \(\$1 \+ ([-0-9.e]+)\):2:\(([0-9.e]+)\) with boxes)");
  std::vector<double> offsets;
  for (auto it = std::sregex_iterator(script->begin(), script->end(), bar); it != std::sregex_iterator(); ++it) {
    offsets.push_back(std::stod((*it)[1].str()));
    EXPECT_NEAR(std::stod((*it)[2].str()), 0.8 / 3, 1e-9);
  }
  ASSERT_EQ(offsets.size(), 3u) << *script;
  EXPECT_NEAR(offsets[0], -0.8 / 3, 1e-9);
  EXPECT_NEAR(offsets[1], 0.0, 1e-12);
  EXPECT_NEAR(offsets[2], 0.8 / 3, 1e-9);
  const auto tics = LinesStartingWith(*script, "set xtics (");
  ASSERT_EQ(tics.size(), 1u);
  EXPECT_NE(tics[0].find("'T1 ax' 1, 'T1 ay' 2, 'M2_roll' 3"), std::string::npos) << tics[0];
  EXPECT_NE(tics[0].find("noenhanced"), std::string::npos);
  // A plot without categories goes back to numeric tics (one gnuplot session draws many plots).
  const auto lines = PlotScript(Sample(), dir_ / "p.svg");
  ASSERT_TRUE(lines);
  EXPECT_EQ(LinesStartingWith(*lines, "set xtics autofreq").size(), 1u);

  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  ASSERT_FALSE(RenderPlot(spec, dir_ / "bars.svg"));
  const std::string svg = ReadAll(dir_ / "bars.svg");
  EXPECT_NE(svg.find("M2_roll"), std::string::npos);
  EXPECT_NE(svg.find("dampers"), std::string::npos);
}

TEST_F(PlotTest, ParameterAxisLabelsAreReadable) {
  EXPECT_EQ(DisplayOf("aux_volume_m3").AxisLabel(), "auxiliary volume Vb [L]");
  EXPECT_EQ(DisplayOf("aux_volume_m3").scale, 1e3);  // 1 m³ = 1000 L
  EXPECT_EQ(DisplayOf("orifice_diameter_m").AxisLabel(), "orifice diameter [mm]");
  EXPECT_EQ(DisplayOf("charge_gauge_pressure_Pa").scale, 1e-5);  // 1 bar = 1e5 Pa
  EXPECT_EQ(DisplayOf("subunit_count").AxisLabel(), "subunit count");
  // Every parameter a sweep or a fit can name has a label that is not its key.
  std::vector<std::string> names = SubunitParameterNames();
  names.insert(names.end(), DamperParameterNames().begin(), DamperParameterNames().end());
  for (const auto& name : names) {
    EXPECT_NE(DisplayOf(name).AxisLabel().find(' '), std::string::npos) << name;
    EXPECT_GT(DisplayOf(name).scale, 0.0) << name;
  }
}

TEST_F(PlotTest, OneGnuplotProcessServesManyPlots) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  // A wrapper that counts its starts.
  const fs::path log = dir_ / "starts.log", wrapper = dir_ / "counting-gnuplot";
  {
    std::ofstream out(wrapper);
    out << "#!/bin/sh\necho start >> '" << log.string() << "'\nexec gnuplot \"$@\"\n";
  }
  fs::permissions(wrapper, fs::perms::owner_all);
  ::setenv("PNEUSHIELD_GNUPLOT", wrapper.c_str(), 1);
  const fs::path plots = dir_ / "plots";
  fs::create_directories(plots);
  for (int i = 0; i < 3; ++i) ASSERT_FALSE(RenderPlot(Sample(), plots / ("p" + std::to_string(i) + ".svg")));
  ASSERT_FALSE(RenderPanels({Sample(), Sample()}, "two", plots / "panels.svg"));
  EXPECT_EQ(ReadAll(log), "start\n");

  // A script that fails (log axis, no positive value) is reported with gnuplot's message, leaves no
  // file, and the session still draws the next plot.
  PlotSpec bad;
  bad.log_y = true;
  bad.series.push_back({"negative", {1, 2}, {-1, -2}});
  const auto warning = RenderPlot(bad, plots / "bad.svg");
  ASSERT_TRUE(warning);
  EXPECT_NE(warning->find("plot bad.svg: gnuplot failed: "), std::string::npos) << *warning;
  EXPECT_NE(warning->find("y"), std::string::npos) << *warning;
  ASSERT_FALSE(RenderPlot(Sample(), plots / "after.svg"));
  EXPECT_NE(ReadAll(plots / "after.svg").find("</svg>"), std::string::npos);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(plots)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"after.svg", "p0.svg", "p1.svg", "p2.svg", "panels.svg"}));
}

TEST_F(PlotTest, EmptyPlotWarns) {
  EXPECT_TRUE(RenderPlot(PlotSpec{}, dir_ / "empty.svg"));
  EXPECT_TRUE(Listing().empty());
}

}  // namespace
}  // namespace pneushield
