// The legend placement: the key box a plot gets lies in a corner free of data, or outside the axes when
// no corner is free or the key is long; checked here against the box the placement reports, with an
// intersection test of its own (points and the segments between consecutive points of a line).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pneushield/report/plot.hpp"

namespace pneushield {
namespace {

// A point within this distance of the box (in graph coordinates) counts as covered: a marker's size.
constexpr double kMarkerReach = 0.01;

bool Inside(const LegendPlacement& p, double gx, double gy) {
  return gx >= p.x0 - kMarkerReach && gx <= p.x1 + kMarkerReach && gy >= p.y0 - kMarkerReach && gy <= p.y1 + kMarkerReach;
}

// Whether the box meets the segment, by sampling it finely (independent of the library's clipping).
bool SegmentInside(const LegendPlacement& p, double ax, double ay, double bx, double by) {
  for (int k = 0; k <= 1000; ++k) {
    const double t = k / 1000.0;
    if (Inside(p, ax + t * (bx - ax), ay + t * (by - ay))) return true;
  }
  return false;
}

bool CoversData(const PlotSpec& spec, const AxisRanges& r, const LegendPlacement& p) {
  for (const PlotSeries& s : spec.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double gx = GraphX(r, s.x[i]), gy = GraphY(r, s.y[i]);
      if (Inside(p, gx, gy)) return true;
      if (i > 0 && s.style != PlotSeries::Style::kPoints &&
          SegmentInside(p, GraphX(r, s.x[i - 1]), GraphY(r, s.y[i - 1]), gx, gy))
        return true;
    }
  return false;
}

bool IsInside(LegendWhere where) {
  return where == LegendWhere::kTopRight || where == LegendWhere::kTopLeft || where == LegendWhere::kBottomLeft ||
         where == LegendWhere::kBottomRight;
}

PlotSeries Points(const std::string& title, std::vector<double> x, std::vector<double> y,
                  PlotSeries::Style style = PlotSeries::Style::kPoints) {
  PlotSeries s;
  s.title = title;
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = style;
  return s;
}

// Ranges given explicitly: points at the top right fill that corner, so the key goes to another one.
TEST(LegendPlacement, DataInTheTopRightSendsTheKeyElsewhere) {
  PlotSpec spec;
  spec.x_range = std::make_pair(0.0, 10.0);
  spec.y_range = std::make_pair(0.0, 10.0);
  std::vector<double> x, y;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) {
      x.push_back(5.0 + 0.25 * i);
      y.push_back(5.0 + 0.25 * j);
    }
  spec.series.push_back(Points("cloud", x, y));
  const AxisRanges r = AxisRangesOf(spec);
  EXPECT_EQ(r.x_min, 0.0);
  EXPECT_EQ(r.y_max, 10.0);
  const LegendPlacement p = ChooseLegendPlacement(spec, r);
  EXPECT_EQ(p.entries, 1);
  ASSERT_TRUE(IsInside(p.where));
  EXPECT_NE(p.where, LegendWhere::kTopRight);
  EXPECT_GT(p.x1, p.x0);
  EXPECT_GT(p.y1, p.y0);
  EXPECT_FALSE(CoversData(spec, r, p));
}

// A line whose only points are far apart still crosses the top corners between them.
TEST(LegendPlacement, SegmentsBetweenPointsCountAsData) {
  PlotSpec spec;
  spec.x_range = std::make_pair(0.0, 1.0);
  spec.y_range = std::make_pair(0.0, 1.0);
  spec.series.push_back(Points("line", {0.0, 0.5, 1.0}, {0.97, 0.97, 0.97}, PlotSeries::Style::kLines));
  const AxisRanges r = AxisRangesOf(spec);
  const LegendPlacement p = ChooseLegendPlacement(spec, r);
  ASSERT_TRUE(p.where == LegendWhere::kBottomLeft || p.where == LegendWhere::kBottomRight);
  EXPECT_FALSE(CoversData(spec, r, p));
  // The same points as markers leave the top right free (no point lies there).
  spec.series[0].style = PlotSeries::Style::kPoints;
  spec.series[0].x = {0.0, 1.0};
  spec.series[0].y = {0.97, 0.03};
  const LegendPlacement markers = ChooseLegendPlacement(spec, r);
  EXPECT_EQ(markers.where, LegendWhere::kTopRight);
  EXPECT_FALSE(CoversData(spec, r, markers));
}

// Data everywhere: no corner is free, the key goes outside the axes.
TEST(LegendPlacement, DataEverywhereSendsTheKeyOutside) {
  PlotSpec spec;
  std::vector<double> x, y;
  for (int i = 0; i <= 400; ++i) {
    x.push_back(i / 400.0);
    y.push_back(std::sin(0.5 * i));  // fills the frame from -1 to 1
  }
  spec.series.push_back(Points("noise", x, y, PlotSeries::Style::kLines));
  const AxisRanges r = AxisRangesOf(spec);
  const LegendPlacement p = ChooseLegendPlacement(spec, r);
  EXPECT_TRUE(p.where == LegendWhere::kOutsideRight || p.where == LegendWhere::kBelow);
  EXPECT_TRUE(p.x0 >= 1.0 || p.y1 <= 0.0);  // beyond the frame
  // The script puts the key there.
  const auto script = PlotScript(spec, "p.svg");
  ASSERT_TRUE(script);
  EXPECT_NE(script->find("set key outside"), std::string::npos) << *script;
}

// More entries than fit a corner go outside even with empty corners; no titled series: no key.
TEST(LegendPlacement, ManyEntriesGoOutsideAndNoEntriesNeedNoKey) {
  PlotSpec spec;
  for (int k = 0; k < kMaxInsideKeyEntries + 1; ++k)
    spec.series.push_back(Points("s" + std::to_string(k), {0.5}, {0.5 + 0.001 * k}));
  const LegendPlacement many = ChooseLegendPlacement(spec, AxisRangesOf(spec));
  EXPECT_EQ(many.entries, kMaxInsideKeyEntries + 1);
  EXPECT_EQ(many.where, LegendWhere::kOutsideRight);
  for (auto& s : spec.series) s.title.clear();
  EXPECT_EQ(ChooseLegendPlacement(spec, AxisRangesOf(spec)).where, LegendWhere::kNone);
}

// Ranges from the data: 4 % margins on a linear axis, tight on a log one, bars from 0; the script sets them.
TEST(LegendPlacement, RangesComeFromTheDataAndAreSetInTheScript) {
  PlotSpec spec;
  spec.log_y = true;
  spec.series.push_back(Points("a", {0.0, 10.0}, {1e-3, 1e2}));
  spec.reference_lines.push_back({5e2, "limit"});
  const AxisRanges r = AxisRangesOf(spec);
  EXPECT_DOUBLE_EQ(r.x_min, -0.4);
  EXPECT_DOUBLE_EQ(r.x_max, 10.4);
  EXPECT_DOUBLE_EQ(r.y_min, 1e-3);
  EXPECT_DOUBLE_EQ(r.y_max, 5e2);  // the reference line is inside
  EXPECT_DOUBLE_EQ(GraphY(r, 1e-3), 0.0);
  EXPECT_DOUBLE_EQ(GraphY(r, 5e2), 1.0);
  const auto script = PlotScript(spec, "p.svg");
  ASSERT_TRUE(script);
  EXPECT_NE(script->find("set xrange [-0.4:10.4]"), std::string::npos) << *script;
  EXPECT_NE(script->find("set yrange [0.001:500]"), std::string::npos) << *script;

  PlotSpec bars;
  bars.series.push_back(Points("b", {1.0, 2.0}, {3.0, 4.0}, PlotSeries::Style::kBars));
  const AxisRanges rb = AxisRangesOf(bars);
  EXPECT_DOUBLE_EQ(rb.x_min, 0.5);
  EXPECT_DOUBLE_EQ(rb.x_max, 2.5);
  EXPECT_DOUBLE_EQ(rb.y_min, 0.0);
}

// A labelled reference line and a label are obstacles too.
TEST(LegendPlacement, ReferenceLinesAndLabelsAreAvoided) {
  PlotSpec spec;
  spec.x_range = std::make_pair(0.0, 1.0);
  spec.y_range = std::make_pair(0.0, 1.0);
  spec.series.push_back(Points("a", {0.5}, {0.5}));
  spec.reference_lines.push_back({0.95, "top"});
  spec.labels.push_back({0.02, 0.05, "a label at the bottom left"});
  const LegendPlacement p = ChooseLegendPlacement(spec, AxisRangesOf(spec));
  EXPECT_EQ(p.where, LegendWhere::kBottomRight);
}

}  // namespace
}  // namespace pneushield
