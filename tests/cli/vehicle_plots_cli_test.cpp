// The vehicle job's figures draw the numbers of its CSVs, and no key of any plot covers data: a small run
// through the CLI with a gnuplot stand-in that keeps the scripts, which are read back panel by panel.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <functional>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "cli_support.hpp"
#include "plot_capture.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::CapturedFigure;
using testing::CapturedPanel;
using testing::RunCli;
using testing::TempDir;

// Scripts and CSVs both print numbers in their shortest round-trip form, so they agree to the last digit;
// this allows for nothing more than the parse.
constexpr double kPrinted = 1e-12;
// A point this close to the key box (graph coordinates) counts as covered: about a marker's size.
constexpr double kMarkerReach = 0.01;
constexpr double kBandLow_Hz = 0.5, kBandHigh_Hz = 20.0;

// Two variants that differ only in the conicity (so the run also draws a stability map), two speeds,
// eigen with a short critical-speed scan, a coarse frequency domain and 5 s of time domain with histories.
nlohmann::json SmallConfig() {
  return {{"kind", "vehicle"},
          {"name", "figures"},
          {"vehicle", {{"intercar", {{"element", "none"}}}}},
          {"analysis",
           {{"speeds_km_h", {250, 300}},
            {"eigen", {{"enabled", true}, {"critical_speed_max_km_h", 350}}},
            {"frequency_domain", {{"enabled", true}, {"f_min_Hz", kBandLow_Hz}, {"f_max_Hz", kBandHigh_Hz}, {"df_Hz", 0.05}}},
            {"time_domain", {{"enabled", true}, {"duration_s", 5}, {"warmup_s", 1}, {"sample_rate_Hz", 100}, {"histories", true}}}}},
          {"variants",
           {{{"label", "A"}, {"set", {{"vehicle.contact.conicity", 0.1}}}},
            {{"label", "B"}, {"set", {{"vehicle.contact.conicity", 0.2}}}}}},
          {"output", {{"plots", true}}}};
}

double Num(const Table& t, std::size_t row, const std::string& column) {
  const TableCell& cell = t.rows[row][t.ColumnIndex(column)];
  if (std::holds_alternative<double>(cell)) return std::get<double>(cell);
  return NAN;  // an empty cell
}
std::string Str(const Table& t, std::size_t row, const std::string& column) {
  const TableCell& cell = t.rows[row][t.ColumnIndex(column)];
  return std::holds_alternative<std::string>(cell) ? std::get<std::string>(cell) : FormatNumber(std::get<double>(cell));
}

using Points = std::vector<std::pair<double, double>>;

Points Of(const PlotSeries& s) {
  Points p;
  for (std::size_t i = 0; i < s.x.size(); ++i) p.emplace_back(s.x[i], s.y[i]);
  return p;
}

void ExpectSame(const Points& drawn, const Points& csv, const std::string& what) {
  ASSERT_EQ(drawn.size(), csv.size()) << what;
  ASSERT_FALSE(csv.empty()) << what;
  for (std::size_t i = 0; i < csv.size(); ++i) {
    for (const auto& [a, b] : {std::make_pair(drawn[i].first, csv[i].first), std::make_pair(drawn[i].second, csv[i].second)}) {
      if (std::isnan(b)) {
        EXPECT_TRUE(std::isnan(a)) << what << " point " << i;
      } else {
        EXPECT_NEAR(a, b, kPrinted * std::max(1.0, std::abs(b))) << what << " point " << i;
      }
    }
  }
}

// Rows of a table where every (column, value) holds, as (x column, y column) points in table order.
Points Rows(const Table& t, const std::vector<std::pair<std::string, std::string>>& where, const std::string& x,
            const std::string& y, const std::function<bool(double)>& x_ok = {}) {
  Points p;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    bool ok = true;
    for (const auto& [column, value] : where) ok = ok && Str(t, r, column) == value;
    if (ok && (!x_ok || x_ok(Num(t, r, x)))) p.emplace_back(Num(t, r, x), Num(t, r, y));
  }
  return p;
}

const CapturedFigure& Figure(const std::vector<CapturedFigure>& figures, const std::string& svg) {
  for (const auto& f : figures)
    if (f.svg == svg) return f;
  ADD_FAILURE() << "no figure " << svg;
  static const CapturedFigure none;
  return none;
}

// The key's box, as the placement chose it for the panel's own spec, meets no point and no segment of a
// line series (sampled finely, independent of the library's clipping), nor a bar; and the script put the
// key where the placement said.
void ExpectKeyClear(const CapturedFigure& figure, const CapturedPanel& panel, std::size_t index) {
  const std::string what = figure.svg + " panel " + std::to_string(index);
  ASSERT_TRUE(panel.ranges_set) << what;
  const AxisRanges r = AxisRangesOf(panel.spec);
  const LegendPlacement p = ChooseLegendPlacement(panel.spec, r, figure.geometry);
  const std::map<LegendWhere, std::string> words = {
      {LegendWhere::kNone, "inside top right"},       {LegendWhere::kTopRight, "inside top right"},
      {LegendWhere::kTopLeft, "inside top left"},     {LegendWhere::kBottomLeft, "inside bottom left"},
      {LegendWhere::kBottomRight, "inside bottom right"}, {LegendWhere::kOutsideRight, "outside right"},
      {LegendWhere::kBelow, "outside center bottom"}};
  EXPECT_NE(panel.key.find(words.at(p.where)), std::string::npos) << what << ": " << panel.key;
  if (p.where == LegendWhere::kNone || p.where == LegendWhere::kOutsideRight || p.where == LegendWhere::kBelow) return;
  auto inside = [&](double gx, double gy) {
    return gx >= p.x0 - kMarkerReach && gx <= p.x1 + kMarkerReach && gy >= p.y0 - kMarkerReach && gy <= p.y1 + kMarkerReach;
  };
  for (const PlotSeries& s : panel.spec.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double gx = GraphX(r, s.x[i]), gy = GraphY(r, s.y[i]);
      if (!std::isfinite(gx) || !std::isfinite(gy)) continue;
      if (s.style == PlotSeries::Style::kBars) {
        // The bar's top edge, over the whole group's width (conservative).
        const double left = GraphX(r, s.x[i] - 0.4), right = GraphX(r, s.x[i] + 0.4);
        for (int k = 0; k <= 20; ++k)
          for (double h : {gy, 0.5 * gy, 0.0})
            EXPECT_FALSE(inside(left + (right - left) * k / 20.0, h)) << what << " bar " << s.title << " " << i;
        continue;
      }
      EXPECT_FALSE(inside(gx, gy)) << what << " series '" << s.title << "' point " << i;
      if (i == 0 || s.style == PlotSeries::Style::kPoints) continue;
      const double px = GraphX(r, s.x[i - 1]), py = GraphY(r, s.y[i - 1]);
      if (!std::isfinite(px) || !std::isfinite(py)) continue;
      for (int k = 1; k < 50; ++k)
        if (inside(px + (gx - px) * k / 50.0, py + (gy - py) * k / 50.0)) {
          ADD_FAILURE() << what << " series '" << s.title << "' segment " << i;
          break;
        }
    }
  }
}

class VehiclePlots : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    out_ = dir_->path() / "out";
    const auto capture = dir_->path() / "capture";
    const auto config = dir_->WriteJson("figures.json", SmallConfig());
    const auto r = RunCli({"run", config.string(), "--out", out_.string()},
                          {"PNEUSHIELD_GNUPLOT=" + testing::CapturingGnuplot(*dir_, capture).string()});
    ASSERT_EQ(r.exit_code, 0) << r.Describe();
    figures_ = new std::vector<CapturedFigure>(testing::CapturedFigures(capture));
  }
  static void TearDownTestSuite() {
    delete figures_;
    delete dir_;
  }
  static Table Csv(const std::string& variant, const std::string& name) { return ReadCsvFile(out_ / variant / name); }

  static TempDir* dir_;
  static std::filesystem::path out_;
  static std::vector<CapturedFigure>* figures_;
};
TempDir* VehiclePlots::dir_ = nullptr;
std::filesystem::path VehiclePlots::out_;
std::vector<CapturedFigure>* VehiclePlots::figures_ = nullptr;

const std::vector<std::string> kCars = {"T1", "M2", "T3"};
const std::vector<std::string> kVariants = {"a", "b"};

TEST_F(VehiclePlots, TheFiguresAreTheDocumentedOnes) {
  std::set<std::string> names;
  for (const auto& f : *figures_) names.insert(f.svg);
  EXPECT_EQ(names, (std::set<std::string>{"sperling_lateral.svg", "sperling_vertical.svg", "rms_per_car_dof.svg",
                                          "motor_car_spectrum_ax.svg", "motor_car_spectrum_ay.svg",
                                          "motor_car_spectrum_az.svg", "motor_car_time_history.svg",
                                          "transmissibility.svg", "root_locus.svg", "least_damping_vs_speed.svg",
                                          "stability_map.svg"}));
}

// A panel per car; per variant the frequency domain's W (a line) then the time domain's maximum (markers)
// over speed, as sperling.csv has them; the three grades as labelled lines.
TEST_F(VehiclePlots, SperlingPanelsDrawSperlingCsv) {
  for (const std::string dir : {"lateral", "vertical"}) {
    const CapturedFigure& f = Figure(*figures_, "sperling_" + dir + ".svg");
    ASSERT_EQ(f.panels.size(), kCars.size());
    for (std::size_t c = 0; c < kCars.size(); ++c) {
      const CapturedPanel& p = f.panels[c];
      ASSERT_EQ(p.spec.series.size(), 2 * kVariants.size()) << dir << " " << kCars[c];
      for (std::size_t v = 0; v < kVariants.size(); ++v) {
        const Table t = Csv(kVariants[v], "sperling.csv");
        for (int m = 0; m < 2; ++m) {
          const std::string method = m == 0 ? "frequency_domain" : "time_domain_max";
          ExpectSame(Of(p.spec.series[2 * v + m]),
                     Rows(t, {{"car", kCars[c]}, {"position", "centre"}, {"direction", dir}, {"method", method}}, "speed_km_h", "W"),
                     "sperling " + dir + " " + kCars[c] + " " + kVariants[v] + " " + method);
          EXPECT_EQ(p.spec.series[2 * v + m].style, m == 0 ? PlotSeries::Style::kLines : PlotSeries::Style::kPoints);
        }
      }
      ASSERT_EQ(p.spec.reference_lines.size(), 3u);
      EXPECT_EQ(p.spec.reference_lines[0].y, 2.5);
      EXPECT_EQ(p.spec.reference_lines[0].label, "2.5 excellent");
      EXPECT_EQ(p.spec.reference_lines[1].label, "2.75 good");
      EXPECT_EQ(p.spec.reference_lines[2].label, "3.0 qualified");
    }
  }
}

// Translational and rotational panels; per variant a bar per car and DOF at the highest speed: the time
// domain's maximum 5-s RMS from rms.csv.
TEST_F(VehiclePlots, RmsBarsDrawRmsCsv) {
  const CapturedFigure& f = Figure(*figures_, "rms_per_car_dof.svg");
  ASSERT_EQ(f.panels.size(), 2u);
  const std::vector<std::string> groups[2] = {{"ax", "ay", "az"}, {"roll", "pitch", "yaw"}};
  for (int g = 0; g < 2; ++g) {
    ASSERT_EQ(f.panels[g].spec.series.size(), kVariants.size());
    for (std::size_t v = 0; v < kVariants.size(); ++v) {
      const Table t = Csv(kVariants[v], "rms.csv");
      Points expected;
      double x = 1.0;
      for (const auto& car : kCars)
        for (const auto& q : groups[g]) {
          const Points row = Rows(t, {{"speed_km_h", "300"}, {"car", car}, {"quantity", q}, {"method", "time_domain_max_5s"}},
                                  "speed_km_h", "value");
          ASSERT_EQ(row.size(), 1u);
          expected.emplace_back(x++, row[0].second);
        }
      ExpectSame(Of(f.panels[g].spec.series[v]), expected, "rms " + kVariants[v]);
      EXPECT_EQ(f.panels[g].spec.series[v].style, PlotSeries::Style::kBars);
    }
  }
}

// A panel per variant: the motor car's Welch spectrum then the frequency domain's, psd.csv's rows up to
// 20 Hz, on 0-20 Hz and four decades below the peak.
TEST_F(VehiclePlots, MotorCarSpectraDrawPsdCsv) {
  for (const std::string axis : {"ax", "ay"}) {
    const CapturedFigure& f = Figure(*figures_, "motor_car_spectrum_" + axis + ".svg");
    ASSERT_EQ(f.panels.size(), kVariants.size());
    double peak = 0.0;
    for (std::size_t v = 0; v < kVariants.size(); ++v) {
      const Table t = Csv(kVariants[v], "psd.csv");
      const CapturedPanel& p = f.panels[v];
      ASSERT_EQ(p.spec.series.size(), 2u);
      const auto upto20 = [](double hz) { return hz > 0.0 && hz <= 20.0; };
      for (int m = 0; m < 2; ++m) {
        const Points rows = Rows(t, {{"speed_km_h", "300"}, {"channel", "M2.floor_centre." + axis},
                                     {"method", m == 0 ? "time_domain" : "frequency_domain"}},
                                 "f_Hz", "psd", upto20);
        ExpectSame(Of(p.spec.series[m]), rows, "spectrum " + axis + " " + kVariants[v]);
        for (const auto& [hz, g] : rows) peak = std::max(peak, g);
      }
      ASSERT_TRUE(p.spec.x_range && p.spec.y_range);
      EXPECT_EQ(*p.spec.x_range, std::make_pair(0.0, 20.0));
      EXPECT_FALSE(p.spec.log_x);
      EXPECT_TRUE(p.spec.log_y);
    }
    for (const auto& p : f.panels) {
      EXPECT_NEAR(p.spec.y_range->second, 2.0 * peak, kPrinted * peak);
      EXPECT_NEAR(p.spec.y_range->first, 1e-4 * peak, kPrinted * peak);
    }
  }
}

// Per variant (rows) the motor car's ax and ay (columns) over the first 10 s: the history CSV's columns.
TEST_F(VehiclePlots, MotorCarTimeHistoryDrawsTheHistoryCsv) {
  const CapturedFigure& f = Figure(*figures_, "motor_car_time_history.svg");
  ASSERT_EQ(f.panels.size(), 2 * kVariants.size());
  for (std::size_t v = 0; v < kVariants.size(); ++v) {
    const Table t = Csv(kVariants[v], "time_history_300kmh.csv");
    for (int a = 0; a < 2; ++a) {
      const std::string column = std::string("M2.floor_centre.") + (a == 0 ? "ax" : "ay") + " [m/s^2]";
      ASSERT_EQ(f.panels[2 * v + a].spec.series.size(), 1u);
      ExpectSame(Of(f.panels[2 * v + a].spec.series[0]), Rows(t, {}, "time_s", column), kVariants[v] + " " + column);
    }
  }
}

// 2 x 2 (primary, secondary by lateral, vertical); per variant the frequency domain's ratio then the time
// domain's inside the track band (the analysis band here, German spectrum), transmissibility.csv's rows of
// the motor car's bogie 1 at the highest speed.
TEST_F(VehiclePlots, TransmissibilityPanelsDrawTheCsvInsideTheTrackBand) {
  const CapturedFigure& f = Figure(*figures_, "transmissibility.svg");
  ASSERT_EQ(f.panels.size(), 4u);
  std::size_t k = 0;
  for (const std::string stage : {"primary", "secondary"})
    for (const std::string dir : {"lateral", "vertical"}) {
      const CapturedPanel& p = f.panels[k++];
      EXPECT_TRUE(p.spec.log_x && p.spec.log_y);
      ASSERT_EQ(p.spec.series.size(), 2 * kVariants.size());
      for (std::size_t v = 0; v < kVariants.size(); ++v) {
        const Table t = Csv(kVariants[v], "transmissibility.csv");
        for (int m = 0; m < 2; ++m) {
          const bool td = m == 1;
          const auto band = [td](double hz) { return !td || (hz >= kBandLow_Hz && hz <= kBandHigh_Hz); };
          ExpectSame(Of(p.spec.series[2 * v + m]),
                     Rows(t, {{"speed_km_h", "300"}, {"car", "M2"}, {"bogie", "1"}, {"stage", stage}, {"direction", dir},
                              {"method", td ? "time_domain" : "frequency_domain"}},
                          "f_Hz", "ratio", band),
                     "transmissibility " + stage + " " + dir + " " + kVariants[v]);
        }
      }
    }
}

// The root locus's lines hold exactly eigen.csv's lateral modes (share >= 0.5, Im s > 0) of 0.2-15 Hz at
// every speed, each once; least damping is least_damped.csv; the stability map is zeta over speed x conicity.
TEST_F(VehiclePlots, StabilityFiguresDrawEigenAndLeastDampedCsv) {
  const CapturedFigure& locus = Figure(*figures_, "root_locus.svg");
  ASSERT_EQ(locus.panels.size(), 1u);
  std::multiset<std::pair<double, double>> drawn, expected;
  for (const PlotSeries& s : locus.panels[0].spec.series)
    if (s.style == PlotSeries::Style::kLinesPoints)
      for (std::size_t i = 0; i < s.x.size(); ++i) drawn.emplace(s.x[i], s.y[i]);
  for (const auto& variant : kVariants) {
    const Table t = Csv(variant, "eigen.csv");
    for (std::size_t r = 0; r < t.rows.size(); ++r)
      if (Num(t, r, "lateral_share") >= 0.5 && Num(t, r, "im_s") > 0 && Num(t, r, "f_Hz") >= 0.2 && Num(t, r, "f_Hz") <= 15)
        expected.emplace(Num(t, r, "re_s"), Num(t, r, "f_Hz"));
  }
  EXPECT_GT(expected.size(), 10u);
  EXPECT_EQ(drawn, expected);

  const CapturedFigure& least = Figure(*figures_, "least_damping_vs_speed.svg");
  ASSERT_EQ(least.panels.size(), 1u);
  ASSERT_EQ(least.panels[0].spec.series.size(), kVariants.size());
  for (std::size_t v = 0; v < kVariants.size(); ++v)
    ExpectSame(Of(least.panels[0].spec.series[v]), Rows(Csv(kVariants[v], "least_damped.csv"), {}, "speed_km_h", "zeta"),
               "least damping " + kVariants[v]);

  const CapturedFigure& map = Figure(*figures_, "stability_map.svg");
  ASSERT_EQ(map.panels.size(), 1u);
  ASSERT_EQ(map.panels[0].spec.series.size(), 1u);
  std::vector<std::array<double, 3>> cells;
  const PlotSeries& s = map.panels[0].spec.series[0];
  for (std::size_t i = 0; i < s.x.size(); ++i) cells.push_back({s.x[i], s.y[i], map.panels[0].third[0][i]});
  std::vector<std::array<double, 3>> want;
  const double conicity[2] = {0.1, 0.2};
  for (std::size_t v = 0; v < kVariants.size(); ++v)
    for (const auto& [speed, zeta] : Rows(Csv(kVariants[v], "least_damped.csv"), {}, "speed_km_h", "zeta"))
      want.push_back({speed, conicity[v], zeta});
  EXPECT_EQ(cells, want);
}

// Every panel of every figure: the key sits where the placement put it and covers no data.
TEST_F(VehiclePlots, NoKeyCoversData) {
  ASSERT_FALSE(figures_->empty());
  for (const CapturedFigure& f : *figures_) {
    if (f.svg.rfind("stability_map", 0) == 0) continue;  // a heat map has a colour box, no key
    for (std::size_t i = 0; i < f.panels.size(); ++i) ExpectKeyClear(f, f.panels[i], i);
  }
}

// The same over the other jobs' plots: the default experiment (characterize, four variants).
TEST(JobPlots, NoKeyCoversDataInTheDefaultExperiment) {
  TempDir dir;
  const auto capture = dir.path() / "capture";
  const auto r = RunCli({"run", std::string(PNEUSHIELD_SOURCE_DIR) + "/experiments/default.json", "--out",
                         (dir.path() / "out").string()},
                        {"PNEUSHIELD_GNUPLOT=" + testing::CapturingGnuplot(dir, capture).string()});
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  const auto figures = testing::CapturedFigures(capture);
  EXPECT_GE(figures.size(), 5u);
  for (const CapturedFigure& f : figures)
    for (std::size_t i = 0; i < f.panels.size(); ++i) ExpectKeyClear(f, f.panels[i], i);
}

}  // namespace
}  // namespace pneushield
