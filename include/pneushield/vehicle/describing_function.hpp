#pragma once
// Describing function K*(f, X) of one windshield subunit at stroke amplitude X: the first-harmonic
// stiffness K' + i K'' of its periodic steady state (Device::RespondSinusoid) on a coarse log grid,
// interpolated (linearly in log f, Re and Im separately; held constant beyond the grid). The frequency
// domain uses it in place of the small-signal linearisation (README "The default train").
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "pneushield/model/subunit.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"
#include "pneushield/vehicle/linear_model.hpp"

namespace pneushield::vehicle {

struct DescribingFunctionOptions {
  double amplitude_m = 1e-3;
  double f_min_Hz = 0.1;
  double f_max_Hz = 40.0;
  int points_per_decade = 5;
  SolverOptions solver;
};

struct DescribingFunction {
  SolveStatus status = SolveStatus::kConverged;  // the worst over the grid
  std::string message;
  double amplitude_m = 0.0;
  std::vector<double> frequency_Hz;
  std::vector<std::complex<double>> stiffness;  // N/m per subunit
  // log(f_i / f_(i-1)) per interval (entry 0 unused), so that a lookup takes one logarithm; filled by
  // SubunitDescribingFunction (left empty, Locate computes it).
  std::vector<double> log_step;
  bool ok() const { return status == SolveStatus::kConverged; }
  std::complex<double> operator()(double frequency_Hz) const;  // Interpolate(Locate(f))
  // The grid interval of f and its log-frequency weight (clamp -1/+1: below/above the grid), so that
  // describing functions on one grid share one search.
  struct GridPosition {
    std::size_t index = 0;
    double weight = 0.0;
    int clamp = 0;
  };
  GridPosition Locate(double frequency_Hz) const;
  std::complex<double> Interpolate(const GridPosition& position) const;
};

// A port's K*(f) between two describing functions: (1 - weight) lo(f) + weight hi(f); weight 0 (hi may
// then be lo) is lo itself, bit for bit.
struct DescribingFunctionBlend {
  DescribingFunctionBlend(std::shared_ptr<const DescribingFunction> lo, std::shared_ptr<const DescribingFunction> hi,
                          double weight);
  std::shared_ptr<const DescribingFunction> lo, hi;
  double weight;
  bool one_grid;  // lo and hi on one frequency grid (SameGrid): At takes a Locate of either
  std::complex<double> operator()(double frequency_Hz) const;
  // The blend at a position on its grid (one_grid).
  std::complex<double> At(const DescribingFunction::GridPosition& position) const;
};

// Whether a and b have the same frequency grid (so that one Locate serves both).
bool SameGrid(const DescribingFunction& a, const DescribingFunction& b);

// Sets the port's describing function and its dynamic_stiffness from it.
void SetDescribingFunction(DescribingFunctionBlend blend, Port* port);

// Numerical non-convergence at a grid point is reported in the status (the point is kept).
DescribingFunction SubunitDescribingFunction(const SubunitParams& subunit, const Ambient& ambient,
                                             const DescribingFunctionOptions& options);

// Sets dynamic_stiffness on every port whose element is a windshield subunit; returns how many.
int ApplyDescribingFunction(const DescribingFunction& function, LinearTrainModel* model);

}  // namespace pneushield::vehicle
