// The vehicle job's progress (--progress jsonl): the cases, critical-speed scans and stability
// analyses counted to their total, and beside them the simulated seconds of time domain.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::TempDir;

// The simulated seconds are sums of sample steps; their total is the sum of warmup_s + duration_s.
constexpr double kSimulatedSecondsTolerance = 1e-9;

std::vector<nlohmann::json> ProgressEvents(const std::string& err) {
  std::vector<nlohmann::json> events;
  std::istringstream in(err);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] == '{') events.push_back(nlohmann::json::parse(line));
  return events;
}

TEST(VehicleProgressCli, JsonLinesCountCasesAndSimulatedSecondsToTheirTotals) {
  TempDir dir;
  // 2 variants x 2 speeds, eigen (one critical-speed scan per variant) and 5 s + 1 s of time domain.
  const nlohmann::json config = {
      {"kind", "vehicle"},
      {"vehicle", {{"intercar", {{"element", "none"}}}}},
      {"analysis",
       {{"speeds_km_h", {250, 300}},
        {"eigen", {{"enabled", true}, {"critical_speed_max_km_h", 400}}},
        {"frequency_domain", {{"enabled", false}}},
        {"time_domain", {{"enabled", true}, {"duration_s", 5}, {"warmup_s", 1}, {"sample_rate_Hz", 100}}}}},
      {"output", {{"plots", false}}},
      {"variants", {{"grid", {{"vehicle.contact.conicity", {0.05, 0.1}}}}}}};
  const auto file = dir.WriteJson("progress.json", config);
  const auto r = RunCli({"run", file.string(), "--out", (dir.path() / "o").string(), "--progress", "jsonl"});
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  const std::vector<nlohmann::json> events = ProgressEvents(r.err);
  ASSERT_FALSE(events.empty()) << r.err;
  const std::size_t total = 2 * 2 + 2;        // cases + critical-speed scans
  const double simulated_total = 2 * 2 * 6.0;  // cases x (warmup_s + duration_s)
  double last_simulated = 0.0;
  std::size_t last_done = 0;
  for (const auto& e : events) {
    EXPECT_EQ(e["task"], "vehicle");
    EXPECT_EQ(e["total"], total);
    EXPECT_EQ(e["simulated_s_total"].get<double>(), simulated_total);
    EXPECT_GE(e["done"].get<std::size_t>(), last_done);
    EXPECT_GE(e["simulated_s"].get<double>(), last_simulated);
    last_done = e["done"].get<std::size_t>();
    last_simulated = e["simulated_s"].get<double>();
  }
  const nlohmann::json& done = events.back();
  EXPECT_EQ(done["event"], "done");
  EXPECT_EQ(done["done"], total);
  EXPECT_NEAR(done["simulated_s"].get<double>(), simulated_total, kSimulatedSecondsTolerance);
}

}  // namespace
}  // namespace pneushield
