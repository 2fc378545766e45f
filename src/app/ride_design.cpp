#include "ride_design.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/frequency_response.hpp"
#include "pneushield/vehicle/train_config.hpp"
#include "vehicle_job_analyses.hpp"
#include "vehicle_job_channels.hpp"
#include "vehicle_job_config.hpp"

namespace pneushield::ride_design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kKmh = vehicle_job::kKmh;

// The floor-centre output of a car that a ride quantity reads.
vehicle::OutputRole FloorRole(int car, RideQuantity quantity) {
  vehicle::OutputRole role;
  role.car = car;
  role.quantity = vehicle::OutputQuantity::kAcceleration;
  role.position = vehicle::OutputPosition::kFloorCentre;
  switch (quantity) {
    case RideQuantity::kSperlingLateral:
    case RideQuantity::kRmsAy: role.direction = vehicle::Axis::kY; break;
    case RideQuantity::kSperlingVertical:
    case RideQuantity::kRmsAz: role.direction = vehicle::Axis::kZ; break;
    case RideQuantity::kRmsAx: role.direction = vehicle::Axis::kX; break;
  }
  return role;
}

bool IsSperling(RideQuantity q) { return q == RideQuantity::kSperlingLateral || q == RideQuantity::kSperlingVertical; }

// The value of a quantity of one car from a frequency-domain result; NaN when the model has no such output.
double CarValue(const vehicle::LinearTrainModel& model, const vehicle_job::FrequencyDomainResult& fd, int car,
                RideQuantity quantity) {
  const int o = model.FindOutput(FloorRole(car, quantity));
  if (o < 0) return kNaN;
  const std::string& name = model.outputs[static_cast<std::size_t>(o)].name;
  const auto& map = IsSperling(quantity) ? fd.sperling : fd.rms;
  const auto it = map.find(name);
  return it == map.end() ? kNaN : it->second;
}

std::string DesignKey(const WindshieldParams& w) {
  return std::to_string(w.subunit_count) + "|" + ToJson(w.subunit).dump() + "|" + ToJson(w.ambient).dump();
}

// Relative violation of value <= limit (0 when it holds or the limit is off).
double OverBy(double value, double limit) {
  if (!std::isfinite(limit) || value <= limit) return 0.0;
  return (value - limit) / limit;
}

}  // namespace

vehicle::TrainParams WithWindshield(const vehicle::TrainParams& train, const WindshieldParams& windshield) {
  vehicle::TrainParams t = train;
  t.intercar.element = vehicle::IntercarElement::kWindshield;
  t.intercar.windshield = windshield;
  t.intercar.windshield.subunit_lateral_positions_m.clear();
  return t;
}

RideSetup MakeRideSetup(const ExperimentConfig& config, const DesignConfig& design) {
  PNEUSHIELD_CHECK(design.is_ride);
  if (config.vehicle.is_null())
    throw InputError("design.target.kind = \"ride\": needs the top-level `vehicle` section (the train the windshield joins; "
                     "`{}` for the default train)");
  RideSetup s;
  s.target = design.ride;
  s.train = vehicle::ParseTrainParams(config.vehicle, "vehicle");
  s.track = vehicle::ParseTrackSection(s.train.track, "vehicle.track");
  s.analysis = vehicle_job::ParseAnalysis(config.analysis);
  if (!s.train.intercar.subunit_positions_m.empty())
    throw InputError("vehicle.intercar.subunit_positions_m: must be [] (the default circle) for design.target.kind = "
                     "\"ride\", whose subunit count varies");
  // Cars by label, or by the type of their car body in the built train (never by the shape of a label).
  const vehicle::LinearTrainModel model = vehicle::BuildTrain(
      WithWindshield(s.train, ApplyDesignVariables(design.study.base, {}, {}, design.study.min_subunit_count)),
      s.analysis.speeds_km_h.front() * kKmh);
  s.car_labels = model.car_labels;
  for (std::size_t t = 0; t < s.target.terms.size(); ++t) {
    const std::string& car = s.target.terms[t].car;
    std::vector<int> cars;
    if (car == "motor") {
      cars = model.CarsOfType(vehicle::CarType::kMotor);
    } else if (car == "trailer") {
      cars = model.CarsOfType(vehicle::CarType::kTrailer);
    } else if (car == "any") {
      for (std::size_t c = 0; c < model.car_labels.size(); ++c) cars.push_back(static_cast<int>(c));
    } else {
      for (std::size_t c = 0; c < model.car_labels.size(); ++c)
        if (model.car_labels[c] == car) cars.push_back(static_cast<int>(c));
    }
    const std::string key = s.target.path + ".objective.terms[" + std::to_string(t) + "].car";
    if (cars.empty())
      throw InputError(key + " = \"" + car + "\": no such car in the train (cars: " + Join(model.car_labels) +
                       "; or a car type: motor, trailer; or any)");
    for (int c : cars)
      if (model.FindOutput(FloorRole(c, s.target.terms[t].quantity)) < 0)
        throw InputError(key + " = \"" + car + "\": car " + model.car_labels[static_cast<std::size_t>(c)] +
                         " has no floor-centre output for " + ToString(s.target.terms[t].quantity));
    s.term_cars.push_back(cars);
  }
  // The joint's checks: the design's own evaluator over design.band_Hz at design.amplitudes_m, with unit
  // target values (only K', the pressures and design.constraints are read from it).
  const std::vector<double> band = design.BandFrequencies();
  DesignTargetValues unit;
  unit.amplitudes_m = design.amplitudes_m;
  unit.frequencies_Hz = band;
  unit.k_storage_N_per_m.assign(design.amplitudes_m.size() * band.size(), 1.0);
  unit.c_eq_Ns_per_m = unit.k_storage_N_per_m;
  s.joint = DesignProblem::FromTarget(unit, ObjectiveKind::kRelativeLeastSquares, ObjectiveWeights{}, design.constraints,
                                      design.solver);
  return s;
}

std::optional<vehicle::DescribingFunction> SpecDescribingFunction(const WindshieldParams& windshield,
                                                                  const vehicle_job::FrequencyDomainSpec& spec) {
  if (!spec.windshield_amplitude_m) return std::nullopt;
  // The options vehicle_job::FrequencyDomain uses, so a cached function gives its result exactly.
  vehicle::DescribingFunctionOptions options;
  options.amplitude_m = *spec.windshield_amplitude_m;
  options.f_min_Hz = spec.f_min_Hz;
  options.f_max_Hz = spec.f_max_Hz;
  return vehicle::SubunitDescribingFunction(windshield.subunit, windshield.ambient, options);
}

RideSpectra RideFrequencyDomain(const vehicle::TrainParams& train, const vehicle::LinearTrainModel& model,
                                const vehicle::TrackSection& track, const vehicle_job::FrequencyDomainSpec& spec,
                                const vehicle::DescribingFunction* describing_function) {
  RideSpectra out;
  vehicle::LinearTrainModel analysed = model;
  // The windshield's linearisation. Statistical: the whole train at the amplitudes its response gives (the
  // subunits, the bilinear dampers and a tabulated contact); otherwise the describing function at the fixed
  // amplitude, applied here (computed when not given); without subunits (traditional windshield, dampers)
  // there is nothing to apply it to.
  const bool has_subunits = train.intercar.element == vehicle::IntercarElement::kWindshield;
  std::optional<vehicle::DescribingFunction> own;
  if (spec.linearization == vehicle_job::Linearization::kStatistical) {
    vehicle::StatisticalResult linearized =
        vehicle_job::Statistical(train, model, track, spec.f_min_Hz, spec.f_max_Hz, spec.df_Hz);
    if (!linearized.converged)
      throw NumericalError("analysis.frequency_domain.linearization = \"statistical\": " + linearized.message);
    analysed = std::move(linearized.frequency_model);
  } else if (spec.windshield_amplitude_m && has_subunits) {
    if (!describing_function) {
      own = SpecDescribingFunction(train.intercar.windshield, spec);
      describing_function = &*own;
    }
    if (!describing_function->ok())
      throw NumericalError("analysis.frequency_domain.windshield_amplitude_m = " + FormatNumber(*spec.windshield_amplitude_m) +
                           ": describing function: " + describing_function->message);
    vehicle::ApplyDescribingFunction(*describing_function, &analysed);
  }
  // The ride channels and the subunits' strokes in one set of spectra: with a describing function every
  // frequency costs a dense solve, shared this way. The ride values are reduced as vehicle_job::FrequencyDomain
  // reduces them (the same values for the same model and grid).
  std::vector<std::string> channels, strokes;
  std::vector<vehicle::RideDirection> directions;
  for (const auto& output : analysed.outputs) {
    if (vehicle_job::IsRideChannel(output) && output.acceleration_map.size() > 0) {
      channels.push_back(output.name);
      directions.push_back(vehicle_job::DirectionOf(output.role));
    } else if (output.role.quantity == vehicle::OutputQuantity::kStroke &&
               output.role.position == vehicle::OutputPosition::kSubunit) {
      strokes.push_back(output.name);
    }
  }
  std::vector<std::string> names = channels;
  names.insert(names.end(), strokes.begin(), strokes.end());
  const vehicle::TrackSpectrum spectrum = vehicle::MakeSpectrum(track);
  std::vector<bool> used(3, false);
  for (auto c : track.components) used[static_cast<std::size_t>(c)] = true;
  const double speed = model.speed_m_s;
  const vehicle::InputPsd input_psd = [&](vehicle::TrackComponent c, double f) {
    return used[static_cast<std::size_t>(c)] ? spectrum.Temporal(c, f, speed) : 0.0;
  };
  const std::vector<double> grid = vehicle::FrequencyGrid(spec.f_min_Hz, spec.f_max_Hz, spec.df_Hz);
  const auto spectra = vehicle::ComputeResponseSpectra(analysed, names, grid, input_psd);
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const std::string& name = channels[c];
    const int column = spectra.OutputIndex(name);
    std::vector<double> psd(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) psd[i] = spectra.psd(static_cast<int>(i), column);
    out.ride.rms[name] = spectra.rms[static_cast<std::size_t>(column)];
    if (directions[c] != vehicle::RideDirection::kLongitudinal)
      out.ride.sperling[name] = vehicle::SperlingFromPsd(grid, psd, directions[c]);
  }
  for (const std::string& name : strokes)
    out.max_stroke_amplitude_m =
        std::max(out.max_stroke_amplitude_m, std::sqrt(2.0) * spectra.rms[static_cast<std::size_t>(spectra.OutputIndex(name))]);
  return out;
}

RideEvaluator::RideEvaluator(RideSetup setup, vehicle_job::FrequencyDomainSpec grid)
    : setup_(std::move(setup)), grid_(std::move(grid)), joint_(setup_.joint) {}

long RideEvaluator::computed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return computed_;
}

RideEvaluation RideEvaluator::Evaluate(const WindshieldParams& windshield) const {
  const std::string key = DesignKey(windshield);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = evaluations_.find(key);
    if (it != evaluations_.end()) return it->second;
  }
  RideEvaluation e = Compute(windshield);
  std::lock_guard<std::mutex> lock(mutex_);
  ++computed_;
  return evaluations_.emplace(key, std::move(e)).first->second;
}

RideEvaluation RideEvaluator::Compute(const WindshieldParams& windshield) const {
  RideEvaluation out;
  const RideTarget& target = setup_.target;
  const RideConstraints& limits = target.constraints;
  out.total_aux_volume_m3 = windshield.subunit_count * windshield.subunit.aux_volume_m3;
  // The joint first: K', pressure ratio, swing and total volume (and the parameters' validity).
  out.design = joint_.Evaluate(windshield);
  out.design.objective = kInf;
  auto fail = [&](const std::string& message) {
    out.design.failed = true;
    out.design.failure_message = message;
    out.design.objective = kInf;
    out.design.constraints.feasible = false;
    out.design.constraints.relative_violation = kInf;
    return out;
  };
  if (out.design.failed) return fail(out.design.failure_message);
  out.min_k_storage_N_per_m = *std::min_element(out.design.k_storage_N_per_m.begin(), out.design.k_storage_N_per_m.end());
  out.max_k_storage_N_per_m = *std::max_element(out.design.k_storage_N_per_m.begin(), out.design.k_storage_N_per_m.end());

  // The describing function of the subunit, shared by every count that tries it.
  std::shared_ptr<const vehicle::DescribingFunction> function;
  if (grid_.windshield_amplitude_m) {
    const std::string subunit_key = ToJson(windshield.subunit).dump() + "|" + ToJson(windshield.ambient).dump();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = functions_.find(subunit_key);
      if (it != functions_.end()) function = it->second;
    }
    if (!function) {
      try {
        function = std::make_shared<const vehicle::DescribingFunction>(*SpecDescribingFunction(windshield, grid_));
      } catch (const std::exception& error) {
        return fail(std::string("describing function: ") + error.what());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      function = functions_.emplace(subunit_key, function).first->second;
    }
    if (!function->ok()) return fail("describing function: " + function->message);
  }

  const vehicle::TrainParams train = WithWindshield(setup_.train, windshield);
  out.term_values.assign(target.terms.size(), {});
  for (double speed_km_h : setup_.analysis.speeds_km_h) {
    RideSpectra fd;
    vehicle::LinearTrainModel model;
    try {
      model = vehicle::BuildTrain(train, speed_km_h * kKmh);
      fd = RideFrequencyDomain(train, model, setup_.track, grid_, function.get());
    } catch (const std::exception& error) {
      return fail(FormatNumber(speed_km_h) + " km/h: " + error.what());
    }
    out.max_stroke_amplitude_m = std::max(out.max_stroke_amplitude_m, fd.max_stroke_amplitude_m);
    out.per_speed.push_back(fd);
    for (std::size_t t = 0; t < target.terms.size(); ++t) {
      double worst = -kInf;
      for (int car : setup_.term_cars[t]) worst = std::max(worst, CarValue(model, fd.ride, car, target.terms[t].quantity));
      out.term_values[t].push_back(worst);
    }
  }
  out.term_reduced = target.ReduceOverSpeeds(out.term_values);
  out.design.objective = target.Combine(out.term_reduced);
  if (!std::isfinite(out.design.objective)) return fail("ride objective is not finite");

  // The ride target's constraints join the joint's in one feasibility and one relative violation.
  out.stroke_margin_m = limits.max_stroke_m - out.max_stroke_amplitude_m;
  out.k_storage_low_margin_N_per_m = out.min_k_storage_N_per_m - limits.min_k_storage_N_per_m;
  out.k_storage_high_margin_N_per_m = limits.max_k_storage_N_per_m - out.max_k_storage_N_per_m;
  out.aux_volume_margin_m3 = limits.max_total_aux_volume_m3 - out.total_aux_volume_m3;
  ConstraintValues& c = out.design.constraints;
  double violation = OverBy(out.max_stroke_amplitude_m, limits.max_stroke_m) +
                     OverBy(out.max_k_storage_N_per_m, limits.max_k_storage_N_per_m) +
                     OverBy(out.total_aux_volume_m3, limits.max_total_aux_volume_m3);
  if (limits.min_k_storage_N_per_m > 0.0 && out.min_k_storage_N_per_m < limits.min_k_storage_N_per_m)
    violation += (limits.min_k_storage_N_per_m - out.min_k_storage_N_per_m) / limits.min_k_storage_N_per_m;
  c.relative_violation += violation;
  c.feasible = c.feasible && out.stroke_margin_m >= 0.0 && out.k_storage_low_margin_N_per_m >= 0.0 &&
               out.k_storage_high_margin_N_per_m >= 0.0 && out.aux_volume_margin_m3 >= 0.0;
  return out;
}

}  // namespace pneushield::ride_design
