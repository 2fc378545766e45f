#include "pneushield/vehicle/linear_model.hpp"

#include <algorithm>

#include "pneushield/core/error.hpp"

namespace pneushield::vehicle {

const char* ToString(TrackComponent component) {
  switch (component) {
    case TrackComponent::kAlignment:
      return "alignment";
    case TrackComponent::kVertical:
      return "vertical";
    case TrackComponent::kCrossLevel:
      return "cross_level";
  }
  return "?";
}

const char* ToString(TravelDirection direction) {
  return direction == TravelDirection::kForward ? "forward" : "backward";
}

std::complex<double> PortLinearization::DynamicStiffness(double omega) const {
  const std::complex<double> s(0.0, omega);
  std::complex<double> k = stiffness + s * damping;
  const int n = InternalStateCount();
  if (n > 0) {
    // C (sI - A)^-1 B s
    Eigen::MatrixXcd m = -A.cast<std::complex<double>>();
    m.diagonal().array() += s;
    const Eigen::VectorXcd x = m.partialPivLu().solve(B.cast<std::complex<double>>());
    k += s * (C.cast<std::complex<double>>() * x)(0);
  }
  return k;
}

int LinearTrainModel::DofIndex(const std::string& name) const {
  for (std::size_t i = 0; i < dofs.size(); ++i)
    if (dofs[i].name == name) return static_cast<int>(i);
  return -1;
}

int LinearTrainModel::OutputIndex(const std::string& name) const {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    if (outputs[i].name == name) return static_cast<int>(i);
  return -1;
}

double LinearTrainModel::DistanceBehindLead(int input) const {
  PNEUSHIELD_CHECK(input >= 0 && input < InputCount()) << "input " << input;
  const double sign = travel == TravelDirection::kForward ? 1.0 : -1.0;
  double lead = sign * inputs.front().x_m;
  for (const TrackInput& in : inputs) lead = std::max(lead, sign * in.x_m);
  return lead - sign * inputs[input].x_m;
}

double LinearTrainModel::InputDelay(int input) const {
  PNEUSHIELD_CHECK(speed_m_s > 0.0) << "speed " << speed_m_s;
  return DistanceBehindLead(input) / speed_m_s;
}

}  // namespace pneushield::vehicle
