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

// A horizontal line across the plot at y (e.g. a grade limit), labelled at its right end just above it.
struct ReferenceLine {
  double y = 0.0;
  std::string label;
};

// Text at a data point (x, y), starting just right of it, in a smaller font.
struct PlotLabel {
  double x = 0.0, y = 0.0;
  std::string text;
};

struct PlotSpec {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<PlotSeries> series;
  // Named x tics (category labels, shown literally and rotated) replacing the numeric ones; empty: numeric.
  std::vector<std::pair<double, std::string>> x_tick_labels = {};  // default member initialisers: positional PlotSpec{...} may stop early
  // Axis ranges (low, high); empty: from the data (AxisRangesOf).
  std::optional<std::pair<double, double>> x_range = std::nullopt, y_range = std::nullopt;
  std::vector<ReferenceLine> reference_lines = {};
  std::vector<PlotLabel> labels = {};
};

struct HeatmapSpec {
  std::string title, x_label, y_label, z_label;
  bool log_x = false, log_y = false;
  // Scattered points (x[i], y[i]) coloured by z[i] on a viridis-like palette; works for grids and
  // random samples alike. Same lengths (PNEUSHIELD_CHECK).
  std::vector<double> x, y, z;
};

// The axis ranges a plot is drawn with; every script sets them explicitly, so the legend placement
// below knows where each point lands. Per axis: the spec's range where given; else the data's extent
// (the finite values, positive ones on a log axis, reference lines and labels included; bars from 0 on a
// linear axis and +-0.5 around their x), tight on a log axis and widened by 4 % each side on a linear
// one; a degenerate extent is widened to +-10 % (+-1 around 0, a factor of 10 on a log axis).
struct AxisRanges {
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  bool log_x = false, log_y = false;
};
AxisRanges AxisRangesOf(const PlotSpec& spec);

// The size of the drawing a plot gets (one panel of a multiplot: its share of the canvas) and its font.
struct PlotGeometry {
  double width_px = 800.0, height_px = 500.0;
  double font_px = 12.0;
};

// Where the key goes. Inside: the corner whose estimated key box (graph coordinates, 0-1 across the
// axes) meets no data: no point, no segment between consecutive points of a line series, no bar, no
// reference line or label. Outside (right of the axes, or below them when the titles are long or the
// panel narrow): when no corner is free or there are more than kMaxInsideKeyEntries entries.
enum class LegendWhere { kNone, kTopRight, kTopLeft, kBottomLeft, kBottomRight, kOutsideRight, kBelow };
struct LegendPlacement {
  LegendWhere where = LegendWhere::kNone;
  int entries = 0;
  // The estimated key box in graph coordinates (inside placements; outside ones lie beyond 0-1).
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;
};
constexpr int kMaxInsideKeyEntries = 8;
LegendPlacement ChooseLegendPlacement(const PlotSpec& spec, const AxisRanges& ranges, const PlotGeometry& geometry = {});
// A data coordinate as a graph coordinate (0 at the low end of the range, 1 at the high end; log10 on a
// log axis; NaN for a non-positive value on a log axis).
double GraphX(const AxisRanges& ranges, double x);
double GraphY(const AxisRanges& ranges, double y);

// The gnuplot script that draws the plot into `output`, without running gnuplot; std::nullopt when
// there is nothing to draw.
std::optional<std::string> PlotScript(const PlotSpec& spec, const std::filesystem::path& output);
std::optional<std::string> HeatmapScript(const HeatmapSpec& spec, const std::filesystem::path& output);
// Panels fill a grid of `columns` columns row by row (1: stacked vertically).
std::optional<std::string> PanelsScript(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const std::filesystem::path& output, int columns = 1);

// Renders to an SVG at svg_path, atomically (gnuplot writes a hidden temp file in the same folder,
// which is renamed on success and removed otherwise). Returns std::nullopt on success, else a warning
// ("gnuplot not found: plot <name> skipped", or gnuplot's error messages). Data go inline in the
// script, so no .dat files are left. One gnuplot process serves every plot of the process (started
// on the first plot, restarted after a failure); the executable is looked up on PATH once, and the
// env var PNEUSHIELD_GNUPLOT overrides it (a name or a path; tests point it at a missing program).
std::optional<std::string> RenderPlot(const PlotSpec& spec, const std::filesystem::path& svg_path);
std::optional<std::string> RenderHeatmap(const HeatmapSpec& spec, const std::filesystem::path& svg_path);
// Several panels in one SVG (gnuplot multiplot), stacked vertically or in a grid of `columns` columns,
// e.g. K' and C_eq vs frequency.
std::optional<std::string> RenderPanels(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const std::filesystem::path& svg_path, int columns = 1);

}  // namespace pneushield
