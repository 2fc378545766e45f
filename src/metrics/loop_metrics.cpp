#include "pneushield/metrics/loop_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"

namespace pneushield {

LoopMetrics ComputeLoopMetrics(const PeriodicLoop& loop) {
  const std::size_t m = loop.force.size();
  if (m < 4 || loop.displacement.size() != m) {
    throw InputError("loop metrics: need at least 4 samples with matching displacement and force, got " +
                     std::to_string(loop.displacement.size()) + " and " + std::to_string(m));
  }
  if (!(loop.amplitude > 0.0) || !(loop.frequency_Hz > 0.0)) {
    throw InputError("loop metrics: amplitude and frequency must be > 0, got amplitude " +
                     FormatNumber(loop.amplitude) + " and frequency " + FormatNumber(loop.frequency_Hz));
  }
  LoopMetrics out;
  out.frequency_Hz = loop.frequency_Hz;
  out.amplitude = loop.amplitude;
  // Discrete Fourier projection (the trapezoid rule on a periodic signal).
  double sum_sin = 0.0;
  double sum_cos = 0.0;
  const double step = 2.0 * M_PI / static_cast<double>(m);
  for (std::size_t j = 0; j < m; ++j) {
    const double theta = loop.phase_of_first_sample_rad + step * static_cast<double>(j);
    sum_sin += loop.force[j] * std::sin(theta);
    sum_cos += loop.force[j] * std::cos(theta);
  }
  out.first_harmonic_sin = 2.0 * sum_sin / static_cast<double>(m);
  out.first_harmonic_cos = 2.0 * sum_cos / static_cast<double>(m);
  const double x_amp = loop.amplitude;
  out.k_storage = out.first_harmonic_sin / x_amp;
  out.k_loss = out.first_harmonic_cos / x_amp;
  out.loss_factor = out.k_storage != 0.0 ? out.k_loss / out.k_storage : 0.0;
  out.k_abs = std::hypot(out.k_storage, out.k_loss);
  out.loss_angle_rad = std::atan2(out.k_loss, out.k_storage);

  double energy = 0.0;
  if (loop.exact_sinusoid) {
    // x = X sin(theta): dx = X cos(theta) dtheta, so the loop integral of F dx is pi*X*a1 exactly
    // (the periodic trapezoid of F dx/dtheta); the closed trapezoid of F dx would add a bias of
    // (2 pi/M)^2/6 that only many samples hide.
    energy = M_PI * x_amp * out.first_harmonic_cos;
  } else {
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t next = (j + 1) % m;
      energy += 0.5 * (loop.force[j] + loop.force[next]) * (loop.displacement[next] - loop.displacement[j]);
    }
  }
  out.energy_per_cycle = energy;
  const double omega = 2.0 * M_PI * loop.frequency_Hz;
  out.c_eq = energy / (M_PI * omega * x_amp * x_amp);

  const auto [min_it, max_it] = std::minmax_element(loop.displacement.begin(), loop.displacement.end());
  const double f_at_max = loop.force[static_cast<std::size_t>(max_it - loop.displacement.begin())];
  const double f_at_min = loop.force[static_cast<std::size_t>(min_it - loop.displacement.begin())];
  out.k_extremes = (f_at_max - f_at_min) / (2.0 * x_amp);
  return out;
}

std::string MetricDefinitions() {
  return "first harmonic F1 = b1*sin(theta) + a1*cos(theta) of the force over one cycle of the stroke "
         "x = X*sin(theta) (discrete Fourier projection on uniform phase samples); k_storage = b1/X; "
         "k_loss = a1/X; loss_factor = k_loss/k_storage; energy_per_cycle = loop integral of F dx: "
         "pi*X*a1 for a simulated sinusoidal stroke (exact for x = X*sin(theta)), the closed trapezoid "
         "integral of F dx over the sampled loop for measured loops and for model loops compared with "
         "them in a fit; c_eq = energy_per_cycle/(pi*omega*X^2); k_extremes = "
         "(F(x_max) - F(x_min))/(2X)";
}

}  // namespace pneushield
