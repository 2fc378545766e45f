#pragma once
// The `vehicle` config section (README "Vehicle" keys), read strictly into TrainParams, and back.
#include <nlohmann/json.hpp>
#include <string>

#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle {

// path: the section's key path ("vehicle"). Unknown keys, wrong types and invalid values throw
// InputError naming the key path, the value and the rule broken. The `track` sub-section is kept raw.
TrainParams ParseTrainParams(const nlohmann::json& section, const std::string& path = "vehicle");
// The resolved section with every default; ParseTrainParams(ToJson(p)) gives p again.
nlohmann::json ToJson(const TrainParams& params);

}  // namespace pneushield::vehicle
