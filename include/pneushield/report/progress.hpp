#pragma once
// Progress of long work (sweeps, fits, Monte Carlo). Three modes:
//  - bar (kAuto on a terminal): one redrawn line "task [####....] 45% 450/1000 12.3/s ETA 0:45",
//    at most ~10 redraws per second;
//  - kJsonLines: one JSON object per line, for tools driving pneushield:
//      {"event":"progress","task":..,"done":n,"total":N,"rate_per_s":..,"eta_s":..,"elapsed_s":..}
//      {"event":"message","task":..,"text":..}
//      {"event":"done","task":..,"done":n,"total":N,"rate_per_s":..,"elapsed_s":..}
//    progress events at most once per second, always followed by the final "done"; with a measure
//    (SetMeasure) every progress and done event also carries "<measure>" and "<measure>_total";
//  - quiet (kQuiet, or kAuto when the stream is not a terminal): nothing.
// eta_s and rate_per_s are null while unknown (nothing done yet, or total == 0 meaning "unknown").
// All members are thread-safe; workers may call Advance concurrently.
#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <ostream>
#include <string>

namespace pneushield {

enum class ProgressMode { kAuto, kJsonLines, kQuiet };

// "auto", "jsonl", "quiet"; InputError listing the valid values otherwise.
ProgressMode ProgressModeFromString(const std::string& s);

class ProgressReporter {
 public:
  // out == nullptr means std::cerr, and then out_is_terminal is ignored and taken from isatty(2).
  // clock: the time source (default std::chrono::steady_clock::now); tests pass a fake one.
  ProgressReporter(std::string task, std::size_t total, ProgressMode mode, std::ostream* out = nullptr,
                   bool out_is_terminal = false,
                   std::function<std::chrono::steady_clock::time_point()> clock = {});
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;
  ~ProgressReporter();  // calls Finish()

  void Advance(std::size_t count = 1);
  // Bar: printed on its own line above the bar; jsonl: a message event; quiet: nothing.
  void Message(const std::string& text);
  // Final update ("done" event / completed bar and newline). Idempotent; later Advance calls are
  // ignored.
  void Finish();

  // A second measure of the work beside the count, for tasks whose units differ in size (the vehicle
  // job: simulated seconds of time domain, "simulated_s"): its name and total. Its progress is reported
  // with the count (jsonl: "<name>": done, "<name>_total": total; bar: " <done>/<total> <name>") and
  // the ETA is taken from it instead of the count. Call before the first Advance.
  void SetMeasure(std::string name, double total);
  void AdvanceMeasure(double amount);

  // Minimum time between updates (defaults: 100 ms bar, 1 s jsonl). Zero reports every Advance;
  // tests use it to avoid sleeping.
  void SetMinInterval(std::chrono::steady_clock::duration interval);

 private:
  enum class Output { kBar, kJsonLines, kQuiet };
  using Clock = std::chrono::steady_clock;

  void EmitLocked(bool final_update);

  const std::string task_;
  const std::size_t total_;
  Output output_;
  std::ostream* out_;
  std::mutex mutex_;
  std::size_t done_ = 0;
  bool finished_ = false;
  const std::function<Clock::time_point()> now_;
  const Clock::time_point start_;
  Clock::time_point last_emit_;
  Clock::duration min_interval_;
  bool emitted_ = false;
  std::string measure_;  // "" without a measure
  double measure_total_ = 0.0;
  double measure_done_ = 0.0;
};

}  // namespace pneushield
