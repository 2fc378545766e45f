#pragma once
// SVG plots rendered by gnuplot. gnuplot is optional at run time: when it is missing or fails, the
// Render* functions return a warning text and never throw, so a run still produces its data files.
//
// Text: every title, axis label and key entry is shown literally (gnuplot `noenhanced`): names
// from user data keep their underscores and carets. Write sub/superscripts as Unicode ("X²") or
// plainly ("C_eq"). Quotes and control characters are escaped; only single-quoted gnuplot strings
// are used, which gnuplot never expands (no `backquote` or @macro substitution).
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pneushield {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;  // same length (PNEUSHIELD_CHECK); non-finite values are gaps
  // kBars: filled boxes from y = 0 (from the bottom of a log axis); several bar series at the same x stand
  // side by side in one group of width 0.8 (a grouped bar chart; x = 1, 2, ... for categories).
  enum class Style { kLines, kPoints, kLinesPoints, kBars } style = Style::kLines;
  bool faint = false;    // thin light grey, no key entry, drawn beneath the others (e.g. raw cycles)
  // Colour-blind-safe palette colour, then dash and point shape beyond the palette, so that up to
  // 35 style indices look different; series given the same index share a look. -1 = the next index.
  int style_index = -1;
};

struct PlotSpec {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<PlotSeries> series;
  // Named x tics (category labels, shown literally and rotated) replacing the numeric ones; empty: numeric.
  std::vector<std::pair<double, std::string>> x_tick_labels;
};

struct HeatmapSpec {
  std::string title, x_label, y_label, z_label;
  bool log_x = false, log_y = false;
  // Scattered points (x[i], y[i]) coloured by z[i] on a viridis-like palette; works for grids and
  // random samples alike. Same lengths (PNEUSHIELD_CHECK).
  std::vector<double> x, y, z;
};

// The gnuplot script that draws the plot into `output`, without running gnuplot; std::nullopt when
// there is nothing to draw.
std::optional<std::string> PlotScript(const PlotSpec& spec, const std::filesystem::path& output);
std::optional<std::string> HeatmapScript(const HeatmapSpec& spec, const std::filesystem::path& output);
std::optional<std::string> PanelsScript(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const std::filesystem::path& output);

// Renders to an SVG at svg_path, atomically (gnuplot writes a hidden temp file in the same folder,
// which is renamed on success and removed otherwise). Returns std::nullopt on success, else a warning
// ("gnuplot not found: plot <name> skipped", or gnuplot's error messages). Data go inline in the
// script, so no .dat files are left. One gnuplot process serves every plot of the process (started
// on the first plot, restarted after a failure); the executable is looked up on PATH once, and the
// env var PNEUSHIELD_GNUPLOT overrides it (a name or a path; tests point it at a missing program).
std::optional<std::string> RenderPlot(const PlotSpec& spec, const std::filesystem::path& svg_path);
std::optional<std::string> RenderHeatmap(const HeatmapSpec& spec, const std::filesystem::path& svg_path);
// Several panels in one SVG, stacked vertically (gnuplot multiplot), e.g. K' and C_eq vs frequency.
std::optional<std::string> RenderPanels(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const std::filesystem::path& svg_path);

}  // namespace pneushield
