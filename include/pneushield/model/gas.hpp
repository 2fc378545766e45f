#pragma once
// Ideal-gas constants and the ambient the windshield works in (SI units).
#include <string>

namespace pneushield {

struct GasProperties {
  double gas_constant_J_per_kgK = 287.05;  // dry air
  double heat_capacity_ratio = 1.4;        // k in the orifice law
};

struct Ambient {
  double pressure_Pa = 101325.0;
  double temperature_K = 293.15;
  bool IsValid(std::string* why) const;
};

}  // namespace pneushield
