#include <algorithm>

#include "pneushield/vehicle/time_domain.hpp"
#include "pneushield/vehicle/track.hpp"

namespace pneushield::vehicle {

InputSource ProfileInputs(const LinearTrainModel& model, const TrackProfile& profile) {
  // Track position of each wheelset: V t + its distance ahead of the rearmost point (the leading one
  // reaches s first), counted in the direction of travel.
  const double sign = model.travel == TravelDirection::kForward ? 1.0 : -1.0;
  double x_min = 0.0;
  for (const TrackInput& in : model.inputs) x_min = std::min(x_min, sign * in.x_m);
  std::vector<double> offsets;
  std::vector<TrackComponent> components;
  for (const TrackInput& in : model.inputs) {
    offsets.push_back(sign * in.x_m - x_min);
    components.push_back(in.component);
  }
  const double v = model.speed_m_s;
  const TrackProfile* track = &profile;
  return [offsets, components, v, track](double t, double* u, double* ud) {
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      const double s = v * t + offsets[i];
      u[i] = track->Value(components[i], s);
      ud[i] = v * track->Slope(components[i], s);
    }
  };
}

}  // namespace pneushield::vehicle
