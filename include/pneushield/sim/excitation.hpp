#pragma once
// Imposed strokes x(t): a sinusoid, or a sampled time series (measured excitation) interpolated by a
// cubic spline so the velocity is continuous (a piecewise-linear stroke would make the BDF integrator
// restart at every sample).
#include <memory>
#include <vector>

namespace pneushield {

class Stroke {
 public:
  virtual ~Stroke() = default;
  virtual double Position(double t) const = 0;
  virtual double Velocity(double t) const = 0;
  // Position and Velocity together (a sinusoid shares one sine-cosine evaluation).
  virtual void Motion(double t, double* x, double* x_dot) const {
    *x = Position(t);
    *x_dot = Velocity(t);
  }
  // Period in s; 0 when the stroke is not periodic.
  virtual double Period() const = 0;
  // True when x(t + T/2) = -x(t): a subunit driven by -x then follows the same orbit half a period later.
  virtual bool HalfWaveSymmetric() const { return false; }
  // The same stroke multiplied by a factor (lateral lever arm in yaw mode).
  virtual std::unique_ptr<Stroke> Scaled(double factor) const = 0;
};

class SinusoidalStroke final : public Stroke {
 public:
  // x = amplitude * sin(2*pi*frequency*t + phase)
  SinusoidalStroke(double amplitude, double frequency_Hz, double phase_rad = 0.0);
  double Position(double t) const override;
  double Velocity(double t) const override;
  void Motion(double t, double* x, double* x_dot) const override;
  double Period() const override { return 1.0 / frequency_Hz_; }
  bool HalfWaveSymmetric() const override { return true; }
  std::unique_ptr<Stroke> Scaled(double factor) const override;
  double amplitude() const { return amplitude_; }
  double frequency_Hz() const { return frequency_Hz_; }
  double phase_rad() const { return phase_rad_; }

 private:
  double amplitude_, frequency_Hz_, phase_rad_, omega_;
};

class SampledStroke final : public Stroke {
 public:
  // Strictly increasing times. period_s > 0 makes the stroke periodic: samples cover one period
  // [t0, t0 + period) and the spline wraps around; period_s == 0 uses a natural spline held constant
  // outside the samples. Throws InputError on bad input.
  SampledStroke(std::vector<double> time_s, std::vector<double> position, double period_s = 0.0);
  ~SampledStroke() override;
  SampledStroke(const SampledStroke&) = delete;
  SampledStroke& operator=(const SampledStroke&) = delete;
  double Position(double t) const override;
  double Velocity(double t) const override;
  double Period() const override { return period_s_; }
  std::unique_ptr<Stroke> Scaled(double factor) const override;
  double start_time() const { return time_s_.front(); }
  double end_time() const { return time_s_.back(); }

 private:
  double Wrap(double t) const;
  std::vector<double> time_s_, position_;
  double period_s_;
  struct Spline;
  std::unique_ptr<Spline> spline_;
};

}  // namespace pneushield
