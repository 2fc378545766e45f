#include "pneushield/sim/characterize.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

bool SameSize(const WarmStart& a, const WarmStart& b, std::size_t g) {
  return g < a.size() && g < b.size() && a[g].size() == b[g].size() && !a[g].empty();
}

// First guess of the orbit at frequency f from the chain's previous orbits (newest last), per orbit
// group: with the slopes d z/d ln(f) of the two newest, the cubic Hermite through them in ln(f)
// (error ~ h^4 instead of the h^3 of a value-only quadratic, so the first Newton step usually lands
// within the acceptance radius); with the newest slope only, its tangent; without slopes, the
// polynomial through up to three previous orbits (quadratic, or the secant with two).
WarmStart PredictOrbit(const std::vector<WarmStart>& history, const std::vector<WarmStart>& slopes,
                       const std::vector<double>& history_f, double f) {
  WarmStart guess = history.back();
  const double u = std::log(f);
  std::size_t points = history.size();
  for (std::size_t h = 0; h + 1 < history.size(); ++h)
    if (history[h].size() != guess.size()) points = std::min(points, history.size() - 1 - h);
  std::vector<double> weight(points);
  for (std::size_t p = 0; p < points; ++p) {
    const std::size_t hp = history.size() - points + p;
    double w = 1.0;
    for (std::size_t q = 0; q < points; ++q) {
      const std::size_t hq = history.size() - points + q;
      if (q != p) w *= (u - std::log(history_f[hq])) / (std::log(history_f[hp]) - std::log(history_f[hq]));
    }
    weight[p] = w;
  }
  const std::size_t last = history.size() - 1;
  for (std::size_t g = 0; g < guess.size(); ++g) {
    if (SameSize(history[last], slopes[last], g)) {
      const std::vector<double>& z2 = history[last][g];
      const std::vector<double>& s2 = slopes[last][g];
      const double u2 = std::log(history_f[last]);
      const bool hermite = last > 0 && SameSize(history[last - 1], slopes[last - 1], g) &&
                           history[last - 1][g].size() == z2.size() && slopes[last - 1][g].size() == z2.size();
      for (std::size_t k = 0; k < z2.size(); ++k) {
        if (!hermite) {
          guess[g][k] = z2[k] + s2[k] * (u - u2);
          continue;
        }
        const double u1 = std::log(history_f[last - 1]);
        const double h = u2 - u1, t = (u - u1) / h;
        const double h00 = (2 * t - 3) * t * t + 1, h10 = ((t - 2) * t + 1) * t, h01 = (3 - 2 * t) * t * t,
                     h11 = (t - 1) * t * t;
        guess[g][k] = h00 * history[last - 1][g][k] + h10 * h * slopes[last - 1][g][k] + h01 * z2[k] + h11 * h * s2[k];
      }
      continue;
    }
    if (points < 2) continue;
    bool same = true;
    for (std::size_t p = 0; p < points; ++p) same = same && history[history.size() - points + p][g].size() == guess[g].size();
    if (!same) continue;
    for (std::size_t k = 0; k < guess[g].size(); ++k) {
      double value = 0.0;
      for (std::size_t p = 0; p < points; ++p) value += weight[p] * history[history.size() - points + p][g][k];
      guess[g][k] = value;
    }
  }
  return guess;
}

// Loops not kept lose their samples as soon as the metrics are taken: freed at once, their memory
// serves the next loop instead of fresh pages (a page fault costs as much as a tenth of a loop).
void DropSamples(LoopResponse& r) {
  std::vector<double>().swap(r.loop.displacement);
  std::vector<double>().swap(r.loop.force);
  std::vector<double>().swap(r.time_s);
  std::vector<double>().swap(r.pressure_a_Pa);
  std::vector<double>().swap(r.pressure_b_Pa);
}

}  // namespace

CharacterizationResult Characterize(const Device& device, std::vector<double> frequencies,
                                    std::vector<double> amplitudes, const CharacterizationOptions& options,
                                    const std::function<void()>& progress) {
  std::sort(frequencies.begin(), frequencies.end());
  const std::size_t nf = frequencies.size();
  const std::size_t na = amplitudes.size();
  CharacterizationResult result;
  result.conditions.resize(nf * na);
  if (nf == 0 || na == 0) return result;

  // The amplitude continuation at the lowest frequency runs first, in ascending amplitude order.
  std::vector<std::size_t> amplitude_order(na);
  for (std::size_t i = 0; i < na; ++i) amplitude_order[i] = i;
  std::stable_sort(amplitude_order.begin(), amplitude_order.end(),
                   [&](std::size_t a, std::size_t b) { return std::abs(amplitudes[a]) < std::abs(amplitudes[b]); });
  // With frequency_slope every orbit also returns its slope along frequency, for the predictor.
  SolverOptions solver = options.solver;
  solver.frequency_slope = options.frequency_slope && options.solver.method == PssMethod::kShooting;
  auto drop_unless_kept = [&](std::size_t index, LoopResponse& response) {
    if (!options.keep_loops && !(index < options.keep_loop.size() && options.keep_loop[index])) DropSamples(response);
  };
  WarmStart warm;
  for (std::size_t a : amplitude_order) {
    ConditionResult& c = result.conditions[a * nf];
    c.frequency_Hz = frequencies[0];
    c.amplitude = amplitudes[a];
    c.response = device.RespondSinusoid(frequencies[0], amplitudes[a], solver, warm.empty() ? nullptr : &warm);
    if (c.response.ok()) warm = c.response.warm_start;
    drop_unless_kept(a * nf, c.response);
    if (progress) progress();
  }

  // Largest amplitudes first: they cost the most steps, and starting them first balances the threads.
  std::vector<std::size_t> chain_order(amplitude_order.rbegin(), amplitude_order.rend());
  ParallelFor(static_cast<int>(na), options.threads, [&](int job) {
    const std::size_t a = chain_order[static_cast<std::size_t>(job)];
    // Converged orbits of the previous frequencies of this chain (newest last), for the predictor.
    std::vector<WarmStart> history{result.conditions[a * nf].response.warm_start};
    std::vector<WarmStart> history_slope{result.conditions[a * nf].response.warm_slope};
    std::vector<double> history_f{frequencies[0]};
    for (std::size_t i = 1; i < nf; ++i) {
      ConditionResult& c = result.conditions[a * nf + i];
      c.frequency_Hz = frequencies[i];
      c.amplitude = amplitudes[a];
      const WarmStart guess = PredictOrbit(history, history_slope, history_f, frequencies[i]);
      c.response = device.RespondSinusoid(frequencies[i], amplitudes[a], solver, guess.empty() ? nullptr : &guess);
      drop_unless_kept(a * nf + i, c.response);
      if (c.response.ok()) {
        history.push_back(c.response.warm_start);
        history_slope.push_back(c.response.warm_slope);
        history_f.push_back(frequencies[i]);
        if (history.size() > 3) {
          history.erase(history.begin());
          history_slope.erase(history_slope.begin());
          history_f.erase(history_f.begin());
        }
      } else {
        history = {history.back()};
        history_slope = {history_slope.back()};
        history_f = {history_f.back()};
      }
      if (progress) progress();
    }
  });
  for (ConditionResult& c : result.conditions) {
    result.periods_integrated += c.response.periods_integrated;
    if (!c.response.ok()) ++result.failures;
  }
  return result;
}

}  // namespace pneushield
