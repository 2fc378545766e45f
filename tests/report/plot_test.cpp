#include "pneushield/report/plot.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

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
    gap.color_index = 3;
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
  // A stand-in that reads the script and fails the way gnuplot does on a script error.
  const fs::path fake = dir_ / "fake-gnuplot";
  {
    std::ofstream out(fake);
    out << "#!/bin/sh\ncat > /dev/null\necho 'line 3: unrecognized plot type' >&2\nexit 1\n";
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

TEST_F(PlotTest, EmptyPlotWarns) {
  EXPECT_TRUE(RenderPlot(PlotSpec{}, dir_ / "empty.svg"));
  EXPECT_TRUE(Listing().empty());
}

}  // namespace
}  // namespace pneushield
