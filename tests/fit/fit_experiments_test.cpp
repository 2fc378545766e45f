// The shipped fit experiments on the shipped synthetic data sets: experiments/fit_intercar_damper.json
// must recover the generating damper parameters within 2 % (issue), and
// experiments/fit_subunit_prototype.json the prototype's Cd 0.62, n 1.3, slope 0.3 m.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "pneushield/app/jobs.hpp"

namespace pneushield {
namespace {

namespace fs = std::filesystem;

struct ExperimentRun {
  int exit_code = -1;
  nlohmann::json fit, summary;
};

// Runs an experiment with its data globs rooted at the source tree and plots off (speed).
ExperimentRun RunExperimentFile(const std::string& name, const std::string& data_glob) {
  const std::string root = PNEUSHIELD_SOURCE_DIR;
  const std::string glob = root + "/" + data_glob;
  const ExperimentConfig config = LoadExperiment(root + "/experiments/" + name,
                                                 {"data.files=[\"" + glob + "\"]", "output.plots=false"});
  const fs::path out = fs::temp_directory_path() / ("pneushield_fit_experiment_" + std::to_string(::getpid()) + "_" + name);
  RunContext context;
  context.command = "fit";
  context.out_dir = out;
  context.threads = 2;
  context.progress = ProgressMode::kQuiet;
  std::ostringstream log;
  context.log = &log;
  ExperimentRun run;
  run.exit_code = RunFitJob(config, context);
  std::ifstream fit(out / "fit.json"), summary(out / "summary.json");
  run.fit = nlohmann::json::parse(fit);
  run.summary = nlohmann::json::parse(summary);
  std::error_code ignored;
  fs::remove_all(out, ignored);
  return run;
}

double Value(const ExperimentRun& run, const std::string& name) { return run.fit["parameters"][name]["value"].get<double>(); }

TEST(FitExperiments, InterCarDamperSetRecoversItsGeneratingParametersWithinTwoPercent) {
  constexpr double kWithin = 0.02;
  const ExperimentRun run = RunExperimentFile("fit_intercar_damper.json", "datasets/intercar-damper-synthetic/*.csv");
  EXPECT_EQ(run.exit_code, kExitOk);
  EXPECT_EQ(run.fit["fit_quality"], "good");
  EXPECT_EQ(run.fit["conditions"].size(), 24u);
  EXPECT_NEAR(Value(run, "series_stiffness_N_per_m"), 8.82e6, kWithin * 8.82e6);
  EXPECT_NEAR(Value(run, "damping_Ns_per_m"), 2452.5e3, kWithin * 2452.5e3);
  EXPECT_NEAR(Value(run, "blowoff_velocity_m_per_s"), 0.004, kWithin * 0.004);
  EXPECT_NEAR(Value(run, "post_blowoff_damping_Ns_per_m"), 49.95e3, kWithin * 49.95e3);
  EXPECT_EQ(run.fit["multistart"]["count"], 4);
}

TEST(FitExperiments, SubunitPrototypeSetRecoversTheChangedParameters) {
  // The records start from rest with 11 cycles, so a little of the sealed subunit's slow start-up
  // transient is left in the averaged loops (visible at 3 mm, 10 Hz): 0.5 % is the tolerance, not
  // the standard errors.
  constexpr double kWithin = 0.005;
  const ExperimentRun run = RunExperimentFile("fit_subunit_prototype.json", "datasets/subunit-prototype-synthetic/*.csv");
  EXPECT_EQ(run.exit_code, kExitOk);
  EXPECT_EQ(run.fit["fit_quality"], "good");
  EXPECT_NEAR(Value(run, "discharge_coefficient"), 0.62, kWithin * 0.62);
  EXPECT_NEAR(Value(run, "polytropic_exponent"), 1.3, kWithin * 1.3);
  EXPECT_NEAR(Value(run, "effective_area_slope_m"), 0.3, kWithin * 0.3);
  EXPECT_TRUE(run.fit["identifiability"]["identifiable"].get<bool>());
  for (const auto& c : run.fit["conditions"]) EXPECT_GT(c["r_squared"].get<double>(), 0.999) << c["label"];
}

}  // namespace
}  // namespace pneushield
