#pragma once
// Ride indices of acceleration signals and spectra (README "Ride indices of measured car-body accelerations"): Sperling W in its spectral form
// (GB/T 5599: B(f)-weighted one-sided PSD over 0.5-40 Hz) and its classical single-sine form, per-window
// Sperling and RMS of time signals, Welch spectra, and EN 12299 mean comfort N_MV.
#include <complex>
#include <vector>

namespace pneushield::vehicle {

enum class RideDirection { kLateral, kVertical, kLongitudinal };
const char* ToString(RideDirection direction);  // "lateral", "vertical", "longitudinal"

// B(f) of README "Ride indices of measured car-body accelerations": B_s vertical, B_w = 1.25 B_s lateral; NaN for longitudinal (no Sperling).
double SperlingWeight(RideDirection direction, double f_Hz);
// W = [ integral_{0.5}^{40} B^2 * 2 G * 1e4 df ]^(1/6.67), G one-sided in (m/s^2)^2/Hz on an ascending
// grid; the trapezoid rule on the grid, clipped to 0.5-40 Hz (the integrand is linear between grid
// points). NaN for longitudinal.
double SperlingFromPsd(const std::vector<double>& f_Hz, const std::vector<double>& psd_one_sided,
                       RideDirection direction);
// W = 0.896 (a^3 F(f) / f)^0.1, a the peak in cm/s^2, F the classical frequency factor (vertical 0.325 f^2
// up to 5.9 Hz, 400/f^2 to 20 Hz, 1 beyond; lateral 0.8 f^2 to 5.4 Hz, 650/f^2 to 26 Hz, 1 beyond).
double SperlingClassicalSine(double peak_m_s2, double f_Hz, RideDirection direction);

struct RideWindow {
  double start_s = 0;   // from the first sample
  double sperling = 0;  // NaN for longitudinal
  double rms = 0;       // after removing the window's mean
};
// Non-overlapping windows of round(window_s * rate) samples (a shorter tail is dropped). In each: mean
// removed, periodic Hann window, one-sided periodogram 2 |X_k|^2 / (rate * sum w^2) (DC and Nyquist not
// doubled), W by SperlingFromPsd on it; RMS of the unwindowed, mean-removed samples.
std::vector<RideWindow> WindowedRide(const std::vector<double>& signal, double sample_rate_Hz, RideDirection direction,
                                     double window_s = 5.0);

struct Spectrum {
  std::vector<double> f_Hz, psd;
};
// Welch: segments of round(segment_s * rate) samples (the whole record if shorter), step round((1 -
// overlap) * length), each mean-removed and Hann-windowed, periodograms averaged; one-sided, normalised
// like WindowedRide, so the sum of psd * df is the Hann-weighted mean square (the variance for stationary
// signals; exactly a^2/2 for a sine on a grid line).
Spectrum Welch(const std::vector<double>& signal, double sample_rate_Hz, double segment_s, double overlap = 0.5);

// One-sided periodogram of one mean-removed, Hann-windowed record (the building block of both above).
Spectrum HannPeriodogram(const double* samples, std::size_t n, double sample_rate_Hz);

// ---- EN 12299 mean comfort -------------------------------------------------------------------------
// Frequency weightings of ISO 2631 / EN 12299 with the ISO 8041 parameters: band limiting 0.4-100 Hz
// (Q 1/sqrt 2); Wd (lateral, longitudinal): a-v transition f3 = f4 = 2 Hz, Q4 0.63, K 1; Wb (vertical):
// f3 = f4 = 16 Hz, Q4 0.55, upward step f5 2.5 Hz Q5 0.9, f6 4 Hz Q6 0.95, K 1.024.
enum class ComfortWeighting { kWb, kWd };
std::complex<double> ComfortWeightingResponse(ComfortWeighting weighting, double f_Hz);
ComfortWeighting ComfortWeightingFor(RideDirection direction);  // vertical Wb, else Wd
// The signal weighted by FFT filtering (mean removed, zero-padded to at least twice its length), then
// the RMS of each non-overlapping window of round(window_s * rate) samples.
std::vector<double> WeightedWindowRms(const std::vector<double>& signal, double sample_rate_Hz, ComfortWeighting weighting,
                                      double window_s = 5.0);
// p-th percentile (0-100), linear interpolation between order statistics; NaN for no values.
double Percentile(std::vector<double> values, double p);
// N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2), the 95th percentiles of the weighted 5-s RMS [m/s^2].
double MeanComfortNmv(double ax_p95_wd, double ay_p95_wd, double az_p95_wb);

}  // namespace pneushield::vehicle
