#include "pneushield/report/progress.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

std::vector<nlohmann::json> ParseLines(const std::string& text) {
  std::vector<nlohmann::json> events;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) events.push_back(nlohmann::json::parse(line));  // throws if not JSON
  return events;
}

TEST(Progress, ModeFromString) {
  EXPECT_EQ(ProgressModeFromString("auto"), ProgressMode::kAuto);
  EXPECT_EQ(ProgressModeFromString("jsonl"), ProgressMode::kJsonLines);
  EXPECT_EQ(ProgressModeFromString("quiet"), ProgressMode::kQuiet);
  try {
    ProgressModeFromString("bar");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("auto, jsonl, quiet"), std::string::npos);
  }
}

TEST(Progress, JsonLinesAreJsonWithMonotoneCounts) {
  std::ostringstream out;
  {
    ProgressReporter progress("sweep", 1000, ProgressMode::kJsonLines, &out);
    progress.SetMinInterval(std::chrono::steady_clock::duration::zero());
    std::vector<std::thread> workers;
    for (int t = 0; t < 4; ++t) {
      workers.emplace_back([&] {
        for (int i = 0; i < 250; ++i) progress.Advance();
      });
    }
    progress.Message("halfway \"there\"");
    for (auto& w : workers) w.join();
  }  // destructor finishes
  const auto events = ParseLines(out.str());
  ASSERT_GE(events.size(), 2u);
  std::size_t last_done = 0;
  int messages = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& e = events[i];
    if (e["event"] == "message") {
      EXPECT_EQ(e["text"], "halfway \"there\"");
      ++messages;
      continue;
    }
    EXPECT_EQ(e["task"], "sweep");
    EXPECT_EQ(e["total"], 1000);
    EXPECT_TRUE(e.contains("elapsed_s"));
    EXPECT_TRUE(e.contains("rate_per_s"));
    const auto done = e["done"].get<std::size_t>();
    EXPECT_GE(done, last_done);
    last_done = done;
    if (e["event"] == "progress") {
      EXPECT_TRUE(e.contains("eta_s"));
    } else {
      EXPECT_EQ(e["event"], "done");
      EXPECT_EQ(i, events.size() - 1);
    }
  }
  EXPECT_EQ(messages, 1);
  EXPECT_EQ(events.back()["event"], "done");
  EXPECT_EQ(events.back()["done"], 1000);
}

// A clock that moves only when told: the reporter's throttling and rates become exact.
struct FakeClock {
  std::chrono::steady_clock::time_point now{std::chrono::hours(1)};
  std::function<std::chrono::steady_clock::time_point()> Source() {
    return [this] { return now; };
  }
  void Advance(double seconds) {
    now += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
  }
};

TEST(Progress, JsonLinesThrottledByDefault) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter progress("fit", 100, ProgressMode::kJsonLines, &out, false, clock.Source());
  for (int i = 0; i < 100; ++i) {
    progress.Advance();
    clock.Advance(0.009);  // 0.9 s in all: below the 1 s interval
  }
  progress.Finish();
  progress.Finish();  // idempotent
  progress.Advance();  // ignored after Finish
  const auto events = ParseLines(out.str());
  ASSERT_EQ(events.size(), 1u);  // finished within the first second: only "done"
  EXPECT_EQ(events[0]["event"], "done");
  EXPECT_EQ(events[0]["done"], 100);
}

TEST(Progress, JsonLinesReportOncePerIntervalWithRateAndEta) {
  FakeClock clock;
  std::ostringstream out;
  {
    ProgressReporter progress("fit", 10, ProgressMode::kJsonLines, &out, false, clock.Source());
    clock.Advance(0.5);
    progress.Advance();  // 0.5 s: within the first interval, not reported
    clock.Advance(1.5);
    progress.Advance(3);  // 2 s: reported, 4 done at 2/s, 6 left: ETA 3 s
    clock.Advance(0.5);
    progress.Advance();  // 0.5 s after the last report: not reported
    clock.Advance(2.5);
  }  // done at 5 s: 5 done, 1/s
  const auto events = ParseLines(out.str());
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0]["event"], "progress");
  EXPECT_EQ(events[0]["done"], 4);
  // Binary fractions of a second are exact in the clock's ticks; 1e-9 covers the tick rounding.
  EXPECT_NEAR(events[0]["elapsed_s"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(events[0]["rate_per_s"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(events[0]["eta_s"].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(events[1]["event"], "done");
  EXPECT_EQ(events[1]["done"], 5);
  EXPECT_NEAR(events[1]["elapsed_s"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(events[1]["rate_per_s"].get<double>(), 1.0, 1e-9);
}

TEST(Progress, QuietPrintsNothing) {
  std::ostringstream out;
  {
    ProgressReporter progress("x", 10, ProgressMode::kQuiet, &out, /*out_is_terminal=*/true);
    for (int i = 0; i < 10; ++i) progress.Advance();
    progress.Message("hello");
  }
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, AutoOnNonTerminalPrintsNothing) {
  std::ostringstream out;
  {
    ProgressReporter progress("x", 10, ProgressMode::kAuto, &out, /*out_is_terminal=*/false);
    for (int i = 0; i < 10; ++i) progress.Advance();
    progress.Message("hello");
  }
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, AutoOnTerminalDrawsBar) {
  std::ostringstream out;
  {
    ProgressReporter progress("sweep", 4, ProgressMode::kAuto, &out, /*out_is_terminal=*/true);
    progress.SetMinInterval(std::chrono::steady_clock::duration::zero());
    progress.Advance(2);
    progress.Message("note");
    progress.Advance(2);
  }
  const std::string text = out.str();
  EXPECT_NE(text.find("sweep ["), std::string::npos);
  EXPECT_NE(text.find("2/4"), std::string::npos);
  EXPECT_NE(text.find("note\n"), std::string::npos);
  EXPECT_NE(text.find("100% 4/4"), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
}

// A measure beside the count: in every event, and the ETA follows its fraction (a fake clock: 10 s
// for a quarter of the measure leaves 30 s, whatever the count says).
TEST(Progress, MeasureIsReportedAndDrivesTheEta) {
  std::ostringstream out;
  auto now = std::chrono::steady_clock::time_point{};
  const auto start = now;
  {
    ProgressReporter progress("vehicle", 4, ProgressMode::kJsonLines, &out, false, [&] { return now; });
    progress.SetMinInterval(std::chrono::steady_clock::duration::zero());
    progress.SetMeasure("simulated_s", 80.0);
    now = start + std::chrono::seconds(10);
    progress.AdvanceMeasure(20.0);
    progress.Advance(3);
    progress.AdvanceMeasure(60.0);
    progress.Advance();
  }
  const auto events = ParseLines(out.str());
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[0]["event"], "progress");
  EXPECT_EQ(events[0]["simulated_s"], 20.0);
  EXPECT_EQ(events[0]["simulated_s_total"], 80.0);
  EXPECT_EQ(events[0]["done"], 0);
  EXPECT_DOUBLE_EQ(events[0]["eta_s"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(events[1]["eta_s"].get<double>(), 30.0);  // 3 of 4 counted: the count alone would say 3.3 s
  EXPECT_DOUBLE_EQ(events[2]["eta_s"].get<double>(), 0.0);
  EXPECT_EQ(events[4]["event"], "done");
  EXPECT_EQ(events[4]["done"], 4);
  EXPECT_EQ(events[4]["simulated_s"], 80.0);
}

}  // namespace
}  // namespace pneushield
