#include "pneushield/vehicle/describing_function.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"
#include "pneushield/sim/device.hpp"

namespace pneushield::vehicle {

std::complex<double> DescribingFunction::operator()(double f) const { return Interpolate(Locate(f)); }

DescribingFunction::GridPosition DescribingFunction::Locate(double f) const {
  PNEUSHIELD_CHECK(!frequency_Hz.empty()) << "empty describing function";
  GridPosition position;
  if (f <= frequency_Hz.front()) {
    position.clamp = -1;
  } else if (f >= frequency_Hz.back()) {
    position.clamp = 1;
  } else {
    const auto it = std::upper_bound(frequency_Hz.begin(), frequency_Hz.end(), f);
    position.index = static_cast<std::size_t>(it - frequency_Hz.begin());
    const std::size_t i = position.index;
    const double step = log_step.size() == frequency_Hz.size() ? log_step[i] : std::log(frequency_Hz[i] / frequency_Hz[i - 1]);
    position.weight = std::log(f / frequency_Hz[i - 1]) / step;
  }
  return position;
}

std::complex<double> DescribingFunction::Interpolate(const GridPosition& position) const {
  if (position.clamp < 0) return stiffness.front();
  if (position.clamp > 0) return stiffness.back();
  const std::size_t i = position.index;
  const double t = position.weight;
  return (1.0 - t) * stiffness[i - 1] + t * stiffness[i];
}

DescribingFunction SubunitDescribingFunction(const SubunitParams& subunit, const Ambient& ambient,
                                             const DescribingFunctionOptions& options) {
  if (!(options.amplitude_m > 0.0))
    throw InputError("windshield_amplitude_m = " + FormatNumber(options.amplitude_m) + ": must be > 0");
  if (!(options.f_min_Hz > 0.0 && options.f_max_Hz > options.f_min_Hz && options.points_per_decade >= 1))
    throw InputError("describing-function grid " + FormatNumber(options.f_min_Hz) + ".." +
                     FormatNumber(options.f_max_Hz) + " Hz: needs 0 < f_min < f_max");
  WindshieldParams one;
  one.subunit_count = 1;
  one.subunit = subunit;
  one.ambient = ambient;
  const Device device(one, ExcitationMode::kLongitudinal);
  DescribingFunction out;
  out.amplitude_m = options.amplitude_m;
  const double decades = std::log10(options.f_max_Hz / options.f_min_Hz);
  const int n = std::max(2, static_cast<int>(std::ceil(decades * options.points_per_decade)) + 1);
  WarmStart warm;
  for (int i = 0; i < n; ++i) {
    const double f = options.f_min_Hz * std::pow(options.f_max_Hz / options.f_min_Hz, static_cast<double>(i) / (n - 1));
    const LoopResponse r =
        device.RespondSinusoid(f, options.amplitude_m, options.solver, warm.empty() ? nullptr : &warm);
    if (!r.ok() && out.ok()) {
      out.status = r.status;
      out.message = "subunit loop at " + FormatNumber(f) + " Hz, " + FormatNumber(options.amplitude_m) + " m: " + r.message;
    }
    if (r.ok()) warm = r.warm_start;
    out.frequency_Hz.push_back(f);
    out.stiffness.emplace_back(r.metrics.k_storage, r.metrics.k_loss);
  }
  out.log_step.assign(out.frequency_Hz.size(), 0.0);
  for (std::size_t i = 1; i < out.frequency_Hz.size(); ++i)
    out.log_step[i] = std::log(out.frequency_Hz[i] / out.frequency_Hz[i - 1]);
  return out;
}

bool SameGrid(const DescribingFunction& a, const DescribingFunction& b) {
  return &a == &b || (a.frequency_Hz == b.frequency_Hz && a.log_step == b.log_step);
}

DescribingFunctionBlend::DescribingFunctionBlend(std::shared_ptr<const DescribingFunction> lo_function,
                                                 std::shared_ptr<const DescribingFunction> hi_function, double weight_hi)
    : lo(std::move(lo_function)), hi(std::move(hi_function)), weight(weight_hi) {
  PNEUSHIELD_CHECK(lo && hi) << "describing-function blend without its functions";
  one_grid = SameGrid(*lo, *hi);
}

std::complex<double> DescribingFunctionBlend::At(const DescribingFunction::GridPosition& position) const {
  if (weight == 0.0) return lo->Interpolate(position);
  return (1.0 - weight) * lo->Interpolate(position) + weight * hi->Interpolate(position);
}

std::complex<double> DescribingFunctionBlend::operator()(double f) const {
  if (one_grid) return At(lo->Locate(f));
  return (1.0 - weight) * (*lo)(f) + weight * (*hi)(f);
}

void SetDescribingFunction(DescribingFunctionBlend blend, Port* port) {
  auto shared = std::make_shared<const DescribingFunctionBlend>(std::move(blend));
  port->describing_function = shared;
  port->dynamic_stiffness = [shared](double f) { return (*shared)(f); };
}

int ApplyDescribingFunction(const DescribingFunction& function, LinearTrainModel* model) {
  const auto shared = std::make_shared<const DescribingFunction>(function);
  int count = 0;
  for (Port& p : model->ports) {
    if (!dynamic_cast<const Subunit*>(p.element.get())) continue;
    SetDescribingFunction(DescribingFunctionBlend(shared, shared, 0.0), &p);
    ++count;
  }
  return count;
}

}  // namespace pneushield::vehicle
