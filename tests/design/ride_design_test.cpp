// The ride target of `design` (design.target.kind "ride"): the reported objective is the objective of the
// returned design, the search finds the best of a brute-force grid, and bad ride configs are refused naming
// the key. A small train problem keeps it fast: one speed, a coarse frequency grid, a short band.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "app/fit_samples.hpp"
#include "app/ride_design.hpp"
#include "cli/cli_support.hpp"
#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_config.hpp"
#include "pneushield/design/design_search.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::ScratchDir;
namespace fs = std::filesystem;

constexpr double kObjectiveRelativeTolerance = 1e-9;

// 300 km/h on the car-body-hunting condition, the ride on 0.5-8 Hz in 0.25 Hz steps, one subunit count.
nlohmann::json SmallRideConfig() {
  nlohmann::json terms = nlohmann::json::array();
  terms.push_back({{"car", "motor"}, {"quantity", "sperling_lateral"}, {"reference", 2.5}});
  terms.push_back({{"car", "M2"}, {"quantity", "rms_ax"}, {"reference", 0.1}});
  return {{"kind", "design"},
          {"name", "ride_test"},
          {"model", "windshield"},
          {"output", {{"plots", false}}},
          {"windshield", {{"subunit_count", 12}, {"subunit", {{"main_volume_m3", 0.0003407}}}}},
          {"vehicle",
           {{"contact", {{"conicity", 0.05}}}, {"secondary", {{"yaw_damper", {{"law", "bilinear"}}}}}}},
          {"analysis",
           {{"speeds_km_h", {300}},
            {"eigen", {{"enabled", false}}},
            {"frequency_domain", {{"f_min_Hz", 0.5}, {"f_max_Hz", 8.0}, {"df_Hz", 0.25}, {"windshield_amplitude_m", 0.002}}}}},
          {"design",
           {{"variables", {{"orifice_diameter_m", {0.5e-3, 5e-3}}, {"aux_volume_m3", {1e-3, 20e-3}}}},
            {"subunit_count", {12, 12}},
            {"amplitudes_m", {0.001}},
            {"band_Hz", {0.5, 3.0}},
            {"frequency_points", 2},
            {"target",
             {{"kind", "ride"},
              {"objective", {{"combine", "sum"}, {"terms", terms}}},
              {"search_grid", {{"f_min_Hz", 0.5}, {"f_max_Hz", 8.0}, {"df_Hz", 0.25}}},
              {"verify_time_domain", false},
              {"map_points", 0}}},
            {"algorithm", {{"global_evaluations", 24}, {"local_evaluations", 24}}}}}};
}

ride_design::RideEvaluator MakeEvaluator(const ExperimentConfig& config, const DesignConfig& design) {
  ride_design::RideSetup setup = ride_design::MakeRideSetup(config, design);
  vehicle_job::FrequencyDomainSpec grid = setup.analysis.frequency_domain;
  grid.f_min_Hz = design.ride.search_grid.f_min_Hz;
  grid.f_max_Hz = design.ride.search_grid.f_max_Hz;
  grid.df_Hz = design.ride.search_grid.df_Hz;
  return ride_design::RideEvaluator(setup, grid);
}

double UnitCoordinate(const DesignVariable& v, double x) { return std::log(x / v.lower) / std::log(v.upper / v.lower); }

TEST(RideDesign, ReportedObjectiveEqualsTheObjectiveRecomputedAtTheReturnedDesign) {
  ScratchDir dir;
  const fs::path file = dir.path() / "ride.json";
  nlohmann::json raw = SmallRideConfig();
  raw["design"]["algorithm"] = {{"global_evaluations", 8}, {"local_evaluations", 6}};
  testing::WriteText(file, raw.dump(2));
  const auto run = RunCli({"design", "--config", file.string(), "--out", (dir.path() / "out").string(), "--progress", "quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.Describe();
  const nlohmann::json doc = nlohmann::json::parse(testing::ReadText(dir.path() / "out" / "design.json"));
  ASSERT_TRUE(doc["best"].is_object());
  const double reported = doc["best"]["objective"].get<double>();

  // A fresh evaluator (no cache shared with the run) at the reported variables.
  const ExperimentConfig config = ParseExperiment(raw, file);
  const DesignConfig design = ParseDesignConfig(config);
  const ride_design::RideEvaluator evaluator = MakeEvaluator(config, design);
  std::vector<double> values;
  for (const DesignVariable& v : design.study.variables) values.push_back(doc["best"]["variables"][v.name].get<double>());
  const auto e = evaluator.Evaluate(
      ApplyDesignVariables(design.study.base, design.study.variables, values, doc["best"]["subunit_count"].get<int>()));
  ASSERT_TRUE(e.design.ok()) << e.design.failure_message;
  EXPECT_NEAR(e.design.objective, reported, kObjectiveRelativeTolerance * std::abs(reported));
  // The objective is the configured combination of its terms.
  ASSERT_EQ(e.term_reduced.size(), 2u);
  EXPECT_NEAR(e.design.objective, e.term_reduced[0] / 2.5 + e.term_reduced[1] / 0.1,
              kObjectiveRelativeTolerance * std::abs(reported));
  EXPECT_DOUBLE_EQ(doc["best"]["search_grid"]["terms"][0]["value"].get<double>(), e.term_reduced[0]);
}

TEST(RideDesign, SearchIsWithinAGridStepOfTheBestOfABruteForceGrid) {
  const nlohmann::json raw = SmallRideConfig();
  const ExperimentConfig config = ParseExperiment(raw, "ride_test.json");
  const DesignConfig design = ParseDesignConfig(config);
  const ride_design::RideEvaluator evaluator = MakeEvaluator(config, design);
  const DesignSearchResult result = RunDesignSearch(
      [&evaluator](const WindshieldParams& p) { return evaluator.Evaluate(p).design; }, design.study, 2);
  ASSERT_GE(result.best, 0);
  const CountDesign& best = result.by_count[static_cast<std::size_t>(result.best)];

  // The grid: 6 x 6 points, log-spaced over the bounds (the search's unit box, evenly).
  constexpr int kPoints = 6;
  const double step = 1.0 / (kPoints - 1);
  double grid_best = HUGE_VAL;
  std::vector<double> grid_best_u;
  for (int i = 0; i < kPoints; ++i)
    for (int j = 0; j < kPoints; ++j) {
      std::vector<double> u = {i * step, j * step}, x;
      for (std::size_t k = 0; k < 2; ++k) {
        const DesignVariable& v = design.study.variables[k];
        x.push_back(v.lower * std::pow(v.upper / v.lower, u[k]));
      }
      const auto e = evaluator.Evaluate(ApplyDesignVariables(design.study.base, design.study.variables, x, 12));
      if (e.design.ok() && e.design.constraints.feasible && e.design.objective < grid_best) {
        grid_best = e.design.objective;
        grid_best_u = u;
      }
    }
  ASSERT_FALSE(grid_best_u.empty());
  // No worse than the grid's best, and within a grid step of it.
  EXPECT_LE(best.objective(), grid_best * (1.0 + kObjectiveRelativeTolerance));
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_LE(std::abs(UnitCoordinate(design.study.variables[k], best.variables[k]) - grid_best_u[k]), step + 1e-12)
        << design.study.variables[k].name;
}

// A fit.json (and the config.resolved.json beside it, the shipped prototype fit) whose estimate is the base
// subunit's discharge coefficient, polytropic exponent and effective-area slope, with a diagonal covariance
// of standard deviation `sd` in every fitted coordinate.
std::string WriteTinyFit(const fs::path& dir, const WindshieldParams& base, double sd) {
  fs::create_directories(dir);
  testing::WriteText(dir / "config.resolved.json", testing::ReadText(fs::path(PNEUSHIELD_SOURCE_DIR) / "experiments/fit_subunit_prototype.json"));
  const FitConfig fit = LoadFitConfig(dir / "config.resolved.json", "test", false);
  const std::size_t p = fit.spec.free.size();
  nlohmann::json matrix = nlohmann::json::array(), coordinates = nlohmann::json::array(), parameters = nlohmann::json::object();
  const nlohmann::json subunit = ToJson(base.subunit);
  for (std::size_t a = 0; a < p; ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t b = 0; b < p; ++b) row.push_back(a == b ? sd * sd : 0.0);
    matrix.push_back(row);
    coordinates.push_back(CoordinateName(fit.spec.free[a]));
    parameters[fit.spec.free[a].name] = {{"value", subunit.at(fit.spec.free[a].name)}};
  }
  const nlohmann::json doc = {{"covariance", {{"available", true}, {"rank_deficient", false}, {"matrix", matrix},
                                              {"coordinates", coordinates}}},
                              {"parameters", parameters},
                              {"rms_residual_N", 1.0},
                              {"residual_count", 100},
                              {"effective_points", 100},
                              {"conditions", nlohmann::json::array({1})},
                              {"solver", {{"converged", true}}},
                              {"data_files", nlohmann::json::array()}};
  testing::WriteText(dir / "fit.json", doc.dump(2));
  return (dir / "fit.json").string();
}

nlohmann::json RunRobust(const ScratchDir& dir, const std::string& name, double sd) {
  nlohmann::json raw = SmallRideConfig();
  raw["design"]["algorithm"] = {{"global_evaluations", 8}, {"local_evaluations", 6}};
  const ExperimentConfig config = ParseExperiment(raw, "ride_test.json");
  const DesignConfig design = ParseDesignConfig(config);
  const std::string fit = WriteTinyFit(dir.path() / (name + "_fit"), design.study.base, sd);
  raw["design"]["target"]["robust"] = {{"fit_result", fit}, {"samples", 4}, {"seed", 3}, {"quantile", 0.75}};
  const fs::path file = dir.path() / (name + ".json");
  testing::WriteText(file, raw.dump(2));
  const fs::path out = dir.path() / (name + "_out");
  const auto run = RunCli({"design", "--config", file.string(), "--out", out.string(), "--progress", "quiet"});
  EXPECT_EQ(run.exit_code, 0) << run.Describe();
  return nlohmann::json::parse(testing::ReadText(out / "design.json"));
}

constexpr double kQuantileRelativeTolerance = 1e-12;

TEST(RideDesign, RobustDesignsQuantileIsNoWorseThanTheNominalOptimumsAtTheSameSamples) {
  ScratchDir dir;
  const nlohmann::json doc = RunRobust(dir, "robust", 0.05);
  ASSERT_TRUE(doc["robust"]["robust_design"].is_object());
  const nlohmann::json& robust = doc["robust"]["robust_design"];
  const nlohmann::json& nominal = doc["robust"]["nominal_design"];
  ASSERT_EQ(robust["sample_objectives"].size(), 4u);
  ASSERT_EQ(nominal["sample_objectives"].size(), 4u);
  const double robust_q = robust["quantile_objective"].get<double>();
  const double nominal_q = nominal["quantile_objective"].get<double>();
  EXPECT_LE(robust_q, nominal_q * (1.0 + kQuantileRelativeTolerance));
  // The reported quantile is the 0.75 quantile (type 7) of the reported per-sample objectives.
  for (const nlohmann::json* d : {&robust, &nominal}) {
    std::vector<double> j = (*d)["sample_objectives"].get<std::vector<double>>();
    std::sort(j.begin(), j.end());
    const double h = 0.75 * 3.0;  // (n - 1) p
    const double expected = j[2] + (h - 2.0) * (j[3] - j[2]);
    EXPECT_NEAR((*d)["quantile_objective"].get<double>(), expected, kQuantileRelativeTolerance * std::abs(expected));
  }
  EXPECT_DOUBLE_EQ(doc["best"]["objective"].get<double>(), robust_q);
  // The samples spread: not every sample has the nominal parameters.
  EXPECT_NE(doc["robust"]["sample_parameters"][0], doc["robust"]["sample_parameters"][1]);
}

TEST(RideDesign, RobustObjectiveEqualsTheNominalOneWhenTheCovarianceVanishes) {
  ScratchDir dir;
  // sd 1e-12 in the fitted coordinates: every sample is the base subunit's parameters to within rounding.
  const nlohmann::json doc = RunRobust(dir, "tight", 1e-12);
  ASSERT_TRUE(doc["robust"]["robust_design"].is_object());
  constexpr double kVanishingSpreadTolerance = 1e-8;  // relative: the loop solver's response to a 1e-12 shift
  for (const char* which : {"robust_design", "nominal_design"}) {
    const nlohmann::json& d = doc["robust"][which];
    const double nominal = d["objective"].get<double>();
    EXPECT_NEAR(d["quantile_objective"].get<double>(), nominal, kVanishingSpreadTolerance * std::abs(nominal)) << which;
  }
}

TEST(RideDesign, BadRideConfigsAreRefusedNamingTheKey) {
  ScratchDir dir;
  struct Case {
    std::string name;
    nlohmann::json config;
    std::string message;
  };
  std::vector<Case> cases;
  {
    nlohmann::json c = SmallRideConfig();
    c["design"]["target"]["objective"]["terms"][0]["quantity"] = "sperling_longitudinal";
    cases.push_back({"quantity", c,
                     "design.target.objective.terms[0].quantity = \"sperling_longitudinal\": unknown quantity (valid: "
                     "sperling_lateral, sperling_vertical, rms_ax, rms_ay, rms_az)"});
  }
  {
    nlohmann::json c = SmallRideConfig();
    c["design"]["target"]["objective"]["terms"][1]["car"] = "M7";
    cases.push_back({"car", c,
                     "design.target.objective.terms[1].car = \"M7\": no such car in the train (cars: T1, M2, T3; or a "
                     "car type: motor, trailer; or any)"});
  }
  {
    nlohmann::json c = SmallRideConfig();
    c.erase("vehicle");
    cases.push_back({"vehicle", c, "design.target.kind = \"ride\": needs the top-level `vehicle` section"});
  }
  for (const Case& c : cases) {
    const fs::path file = dir.path() / (c.name + ".json");
    testing::WriteText(file, c.config.dump(2));
    for (const char* command : {"validate", "design"}) {
      std::vector<std::string> args = {command, file.string()};
      if (std::string(command) == "design")
        args = {command, "--config", file.string(), "--out", (dir.path() / ("out_" + c.name)).string()};
      const auto run = RunCli(args);
      EXPECT_EQ(run.exit_code, 1) << c.name << " " << command << "\n" << run.Describe();
      EXPECT_NE(run.err.find(c.message), std::string::npos) << c.name << " " << command << "\n" << run.err;
    }
    EXPECT_FALSE(fs::exists(dir.path() / ("out_" + c.name))) << c.name << ": no partial output";
  }
}

}  // namespace
}  // namespace pneushield
