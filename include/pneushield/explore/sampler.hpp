#pragma once
// Design-space samplers: a full grid, a Latin hypercube, or a Sobol low-discrepancy sequence (GSL's
// gsl_qrng_sobol) over box bounds. Every sampler is a pure function of its options: the same options
// give the same points, in the same order, on every platform (the Latin hypercube draws from
// std::mt19937_64, whose output the C++ standard fixes, and never from std:: distributions, whose
// output is implementation-defined).
#include <cstdint>
#include <string>
#include <vector>

namespace pneushield {

// One design variable: a parameter name (config key, see config/parameter_names.hpp) and inclusive
// bounds. Integer variables ("subunit_count") take integer values only.
struct ExploreVariable {
  std::string name;
  double lower = 0.0;
  double upper = 0.0;
  bool integer = false;
  // Number of distinct values an integer variable can take (upper - lower + 1); 0 for continuous.
  long IntegerLevels() const;
};

enum class SamplerType { kGrid, kLatinHypercube, kSobol };
// "grid", "latin_hypercube", "sobol"; InputError listing the valid names otherwise.
SamplerType SamplerTypeFromString(const std::string& name);
std::string ToString(SamplerType type);

struct SamplerOptions {
  SamplerType type = SamplerType::kSobol;
  // Grid: values per continuous variable, evenly spaced with both bounds included (1: the midpoint).
  // An integer variable takes min(points_per_variable, its number of integers) evenly spread integers.
  int points_per_variable = 5;
  // Latin hypercube and Sobol: number of points.
  int count = 256;
  // Latin hypercube: seeds the permutations and the jitter inside each stratum. Sobol (the sequence
  // from its first point, the origin, so that 2^m points are balanced: use powers of 2): seeds a random
  // digital shift (XOR of each coordinate's 30 fraction bits), which keeps the net property of the
  // sequence; the same seed always gives the same shift.
  std::uint64_t seed = 0;
  // Names the key (explore.sampler.*), value and rule broken.
  bool IsValid(std::string* why) const;
};

// Largest dimension the Sobol sampler supports (GSL's table).
int MaxSobolDimension();
// Number of points the sampler produces for these variables (grid: product of the level counts).
// Throws InputError when a grid would exceed kMaxExplorePoints.
long SampleCount(const std::vector<ExploreVariable>& variables, const SamplerOptions& options);
constexpr long kMaxExplorePoints = 10'000'000;

// Latin hypercube or Sobol points in [0, 1)^dimension, point i is samples[i] (InputError for the grid,
// which has no unit-cube form independent of the variables' integer levels).
std::vector<std::vector<double>> SampleUnitCube(int dimension, const SamplerOptions& options);

// Design points in physical units, one vector per point with one value per variable (same order as
// `variables`). Continuous: lower + u*(upper - lower). Integer: lower + floor(u*levels), clamped
// (grid: evenly spread integers). Grid order: the last variable varies fastest. Throws InputError on invalid options or bounds.
std::vector<std::vector<double>> GenerateDesignPoints(const std::vector<ExploreVariable>& variables,
                                                      const SamplerOptions& options);

}  // namespace pneushield
