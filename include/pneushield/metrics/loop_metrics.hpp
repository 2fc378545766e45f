#pragma once
// Loop metrics, one definition each (README "Metrics"). Model loops and measured loops (after
// preprocessing) go through the same function, so fit and design compare like with like.
#include <string>
#include <vector>

namespace pneushield {

// One steady cycle sampled uniformly in phase. Sample j sits at phase
// theta_j = phase_of_first_sample_rad + 2*pi*j/M of the stroke x = offset + X*sin(theta).
struct PeriodicLoop {
  double frequency_Hz = 0.0;
  double amplitude = 0.0;  // X of the stroke's first harmonic (m, or rad in yaw mode)
  double phase_of_first_sample_rad = 0.0;
  std::vector<double> displacement;  // m (rad in yaw mode)
  std::vector<double> force;         // N (N m in yaw mode)
  // True only for a simulated sinusoidal stroke, whose displacement is exactly offset + X*sin(theta_j):
  // the loop energy is then pi*X*a1 (spectrally accurate in the sample count). Measured loops (phase
  // averages, not exact sinusoids) leave it false and keep the closed trapezoid integral of F dx.
  bool exact_sinusoid = false;
};

struct LoopMetrics {
  double frequency_Hz = 0.0;
  double amplitude = 0.0;
  double first_harmonic_sin = 0.0;  // b1: force in phase with the stroke
  double first_harmonic_cos = 0.0;  // a1: force in phase with the velocity
  double k_storage = 0.0;           // K' = b1/X
  double k_loss = 0.0;              // K'' = a1/X
  double loss_factor = 0.0;         // K''/K'
  double k_abs = 0.0;               // |K*|
  double loss_angle_rad = 0.0;      // atan2(K'', K')
  double energy_per_cycle = 0.0;    // loop integral of F dx: pi*X*a1 for an exact sinusoid, else the
                                    // closed trapezoid over the sampled loop
  double c_eq = 0.0;                // E/(pi*w*X^2)
  double k_extremes = 0.0;          // (F(x_max) - F(x_min))/(2X)
};

// Throws InputError when the loop has fewer than 4 samples, non-positive amplitude or frequency.
LoopMetrics ComputeLoopMetrics(const PeriodicLoop& loop);

// The definitions as printed into summaries, so every output names what it reports.
std::string MetricDefinitions();

}  // namespace pneushield
