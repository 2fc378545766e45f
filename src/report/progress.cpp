#include "pneushield/report/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <utility>

#include <nlohmann/json.hpp>

#include "pneushield/core/enum_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

constexpr int kBarWidth = 30;

std::string FormatDuration(double seconds) {
  const long long s = std::llround(seconds);
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld", s / 60, s % 60);
  }
  return buffer;
}

}  // namespace

constexpr EnumName<ProgressMode> kProgressModeNames[] = {
    {ProgressMode::kAuto, "auto"}, {ProgressMode::kJsonLines, "jsonl"}, {ProgressMode::kQuiet, "quiet"}};

ProgressMode ProgressModeFromString(const std::string& s) { return EnumFromString(kProgressModeNames, s, "progress mode"); }

ProgressReporter::ProgressReporter(std::string task, std::size_t total, ProgressMode mode, std::ostream* out,
                                   bool out_is_terminal, std::function<Clock::time_point()> clock)
    : task_(std::move(task)),
      total_(total),
      out_(out ? out : &std::cerr),
      now_(clock ? std::move(clock) : std::function<Clock::time_point()>(&Clock::now)),
      start_(now_()) {
  if (!out) out_is_terminal = ::isatty(STDERR_FILENO) == 1;
  switch (mode) {
    case ProgressMode::kAuto: output_ = out_is_terminal ? Output::kBar : Output::kQuiet; break;
    case ProgressMode::kJsonLines: output_ = Output::kJsonLines; break;
    case ProgressMode::kQuiet: output_ = Output::kQuiet; break;
  }
  min_interval_ = output_ == Output::kBar ? Clock::duration(std::chrono::milliseconds(100))
                                          : Clock::duration(std::chrono::seconds(1));
  // The bar appears on the first Advance; jsonl waits a full interval so short tasks only log "done".
  last_emit_ = output_ == Output::kBar ? start_ - min_interval_ : start_;
}

ProgressReporter::~ProgressReporter() {
  try {
    Finish();
  } catch (...) {
    // A failing stream must not turn stack unwinding into std::terminate.
  }
}

void ProgressReporter::SetMinInterval(Clock::duration interval) {
  std::lock_guard<std::mutex> lock(mutex_);
  min_interval_ = interval;
  if (output_ == Output::kBar && !emitted_) last_emit_ = start_ - interval;
}

void ProgressReporter::SetMeasure(std::string name, double total) {
  std::lock_guard<std::mutex> lock(mutex_);
  measure_ = std::move(name);
  measure_total_ = total;
}

void ProgressReporter::AdvanceMeasure(double amount) {
  if (output_ == Output::kQuiet) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  measure_done_ += amount;
  if (now_() - last_emit_ >= min_interval_) EmitLocked(false);
}

void ProgressReporter::Advance(std::size_t count) {
  if (output_ == Output::kQuiet) return;  // no lock needed: output_ never changes
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ += count;
  if (now_() - last_emit_ >= min_interval_) EmitLocked(false);
}

void ProgressReporter::Message(const std::string& text) {
  if (output_ == Output::kQuiet) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (output_ == Output::kJsonLines) {
    *out_ << nlohmann::json{{"event", "message"}, {"task", task_}, {"text", text}}.dump(
                 -1, ' ', false, nlohmann::json::error_handler_t::replace)
          << "\n" << std::flush;
    return;
  }
  // Clear the bar line, print the message, redraw the bar below it.
  *out_ << "\r\033[K" << text << "\n";
  if (emitted_ && !finished_) {
    EmitLocked(false);
  } else {
    *out_ << std::flush;
  }
}

void ProgressReporter::Finish() {
  if (output_ == Output::kQuiet) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  EmitLocked(true);
}

void ProgressReporter::EmitLocked(bool final_update) {
  const auto now = now_();
  last_emit_ = now;
  emitted_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::optional<double> rate, eta;
  if (elapsed > 0 && done_ > 0) rate = static_cast<double>(done_) / elapsed;
  if (rate && total_ > 0) eta = done_ >= total_ ? 0.0 : static_cast<double>(total_ - done_) / *rate;
  // A measure's fraction is the better clock when the counted units differ in size.
  if (!measure_.empty() && measure_total_ > 0.0)
    eta = measure_done_ > 0.0 && elapsed > 0 ? std::optional<double>(std::max(0.0, measure_total_ - measure_done_) *
                                                                      elapsed / measure_done_)
                                             : std::nullopt;

  if (output_ == Output::kJsonLines) {
    nlohmann::json event{{"event", final_update ? "done" : "progress"},
                         {"task", task_},
                         {"done", done_},
                         {"total", total_},
                         {"rate_per_s", rate ? nlohmann::json(*rate) : nlohmann::json(nullptr)}};
    if (!final_update) event["eta_s"] = eta ? nlohmann::json(*eta) : nlohmann::json(nullptr);
    event["elapsed_s"] = elapsed;
    if (!measure_.empty()) {
      event[measure_] = measure_done_;
      event[measure_ + "_total"] = measure_total_;
    }
    *out_ << event.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n" << std::flush;
    return;
  }

  std::string line = "\r\033[K" + task_ + " ";
  if (total_ > 0) {
    const double fraction = std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_));
    const int filled = static_cast<int>(fraction * kBarWidth);
    line += "[" + std::string(filled, '#') + std::string(kBarWidth - filled, '.') + "] ";
    line += std::to_string(static_cast<int>(fraction * 100)) + "% ";
    line += std::to_string(done_) + "/" + std::to_string(total_);
  } else {
    line += std::to_string(done_);
  }
  if (rate) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, " %.3g/s", *rate);
    line += buffer;
  }
  if (!measure_.empty()) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, " %.4g/%.4g ", measure_done_, measure_total_);
    line += buffer + measure_;
  }
  if (final_update) {
    line += " in " + FormatDuration(elapsed) + "\n";
  } else if (eta) {
    line += " ETA " + FormatDuration(*eta);
  }
  *out_ << line << std::flush;
}

}  // namespace pneushield
