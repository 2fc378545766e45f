#include "pneushield/vehicle/train_contact.hpp"

#include <cmath>
#include <filesystem>

#include "pneushield/contact/hertz.hpp"
#include "pneushield/contact/profile.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield::vehicle {
namespace {

namespace fs = std::filesystem;

double NominalRadius(const TrainParams& params) {
  return params.contact.nominal_rolling_radius_m.value_or(params.wheelset.wheel_radius_m);
}

// A built-in profile's name, or a file relative to the config's folder.
contact::Profile Load(const std::string& name_or_path, contact::ProfileKind kind, const std::string& base_folder) {
  for (const std::string& builtin : contact::BuiltInProfileNames(kind))
    if (builtin == name_or_path) return contact::BuiltInProfile(name_or_path, kind);
  fs::path path(name_or_path);
  if (path.is_relative() && !base_folder.empty()) path = fs::path(base_folder) / path;
  return contact::ReadProfileFile(path.string(), kind);
}

// Kalker's coefficients of one wheel's contact in a geometry row at wheel load Q.
contact::LinearCreepCoefficients RowCoefficients(const contact::WheelContact& wheel, double wheel_load_N,
                                                 const contact::ElasticMaterial& material) {
  const contact::HertzContact ellipse = contact::SolveHertz(contact::WheelHertzInput(wheel, wheel_load_N, material));
  if (!ellipse.ok)
    throw InputError("vehicle.contact: the centred wheelset's contact is not Hertzian (cross curvatures wheel " +
                     FormatSignificant(wheel.wheel_curvature_1_per_m, 4) + " 1/m, rail " +
                     FormatSignificant(wheel.rail_curvature_1_per_m, 4) + " 1/m): a conformal pair");
  return contact::KalkerLinearCoefficients(ellipse, material);
}

// The profiles and their mounting from the keys.
contact::ProfilePair ProfilePairOf(const ContactParams& c, const WheelsetParams& wheelset, const std::string& base_folder) {
  contact::ProfilePair pair;
  pair.wheel_left = Load(c.wheel_profile, contact::ProfileKind::kWheel, base_folder);
  pair.rail_left = Load(c.rail_profile, contact::ProfileKind::kRail, base_folder);
  pair.wheel_right = c.wheel_profile_right.empty() ? pair.wheel_left
                                                   : Load(c.wheel_profile_right, contact::ProfileKind::kWheel, base_folder);
  pair.rail_right = c.rail_profile_right.empty() ? pair.rail_left
                                                 : Load(c.rail_profile_right, contact::ProfileKind::kRail, base_folder);
  pair.mounting.track_gauge_m = c.track_gauge_m;
  pair.mounting.rail_inclination = c.rail_inclination;
  pair.mounting.flange_back_spacing_m = c.flange_back_spacing_m;
  pair.mounting.taping_line_offset_m = c.taping_line_offset_m;
  pair.mounting.nominal_rolling_radius_m = c.nominal_rolling_radius_m.value_or(wheelset.wheel_radius_m);
  return pair;
}

// Kik and Piotrowski's virtual penetration as a share of the Hertz approach.
constexpr double kPatchPenetrationFactor = 0.55;

// The vertical elastic approach of the centred wheelset's left contact (rigid geometry) at wheel load Q.
double CentredVerticalApproach_m(const ContactParams& c, double wheel_load_N) {
  const contact::WheelContact w = c.geometry_table->At(0.0).left;
  const contact::HertzContact e = contact::SolveHertz(contact::WheelHertzInput(w, wheel_load_N, c.material));
  if (!e.ok)
    throw InputError("vehicle.contact.load_sharing = \"patch\": the centred wheelset's contact is not Hertzian (cross "
                     "curvatures wheel " + FormatSignificant(w.wheel_curvature_1_per_m, 4) + " 1/m, rail " +
                     FormatSignificant(w.rail_curvature_1_per_m, 4) + " 1/m): a conformal pair; use \"point\"");
  return e.approach_m / std::cos(w.contact_angle_rad);
}

}  // namespace

std::string ToString(ContactGeometryKind kind) {
  switch (kind) {
    case ContactGeometryKind::kConical: return "conical";
    case ContactGeometryKind::kProfiles: return "profiles";
    case ContactGeometryKind::kDeltaRTable: return "delta_r_table";
  }
  return "?";
}

std::string ToString(ContactLoadSharing sharing) {
  return sharing == ContactLoadSharing::kPatch ? "patch" : "point";
}

void PrepareContact(ContactParams* c, const WheelsetParams& wheelset, const std::string& base_folder) {
  c->geometry_table.reset();
  c->patch_tables.clear();
  c->smoothed_table.reset();
  c->delta_r.reset();
  const double r0 = c->nominal_rolling_radius_m.value_or(wheelset.wheel_radius_m);
  contact::ConicityOptions conicity;
  conicity.nominal_rolling_radius_m = r0;
  if (c->geometry == ContactGeometryKind::kProfiles) {
    const contact::ProfilePair pair = ProfilePairOf(*c, wheelset, base_folder);
    contact::ContactGeometryOptions options;
    options.y_max_m = c->table_half_range_m;
    options.y_step_m = c->table_step_m;
    auto table = std::make_shared<contact::ContactGeometryTable>(contact::ComputeContactGeometry(pair, options));
    auto delta_r = std::make_shared<contact::DeltaRFunction>();
    for (const auto& row : table->rows()) {
      delta_r->y_m.push_back(row.y_m);
      delta_r->delta_r_m.push_back(row.DeltaR());
    }
    // EN 15302's e: the distance between the centred wheelset's contact points.
    conicity.contact_distance_m = 2.0 * wheelset.half_gauge_m;
    // The rigid point's time-domain table (the patch has its own tables, PrepareContact(TrainParams*)).
    if (c->load_sharing == ContactLoadSharing::kPoint)
      c->smoothed_table = std::make_shared<contact::ContactGeometryTable>(
          contact::SmoothedContactGeometry(*table, c->table_smoothing_m));
    c->geometry_table = std::move(table);
    c->delta_r = std::move(delta_r);
  } else if (c->geometry == ContactGeometryKind::kDeltaRTable) {
    fs::path path(c->delta_r_file);
    if (path.is_relative() && !base_folder.empty()) path = fs::path(base_folder) / path;
    c->delta_r = std::make_shared<contact::DeltaRFunction>(
        contact::ReadDeltaRTable(path.string(), c->delta_r_y_column, c->delta_r_column));
    conicity.contact_distance_m = c->contact_distance_m;
  } else {
    return;
  }
  c->profile_conicity =
      contact::EquivalentConicity(*c->delta_r, c->linearization_amplitude_m, contact::ConicityMethod::kEn15302, conicity);
}

contact::ContactGeometryTable PatchContactGeometry(const ContactParams& c, const WheelsetParams& wheelset,
                                                   double wheel_load_N, const std::string& base_folder) {
  PNEUSHIELD_CHECK(c.geometry == ContactGeometryKind::kProfiles && c.geometry_table) << "PrepareContact was not called";
  contact::ContactGeometryOptions options;
  options.y_max_m = c.table_half_range_m;
  options.y_step_m = c.table_step_m;
  // Kik and Piotrowski's virtual penetration: 0.55 of the centred contact's Hertz approach (vertical).
  options.patch_penetration_m = kPatchPenetrationFactor * CentredVerticalApproach_m(c, wheel_load_N);
  return contact::ComputeContactGeometry(ProfilePairOf(c, wheelset, base_folder), options);
}

void PrepareContact(TrainParams* params, const std::string& base_folder) {
  ContactParams* c = &params->contact;
  PrepareContact(c, params->wheelset, base_folder);
  if (c->geometry != ContactGeometryKind::kProfiles || c->load_sharing != ContactLoadSharing::kPatch) return;
  for (int car = 0; car < static_cast<int>(params->cars.size()); ++car) {
    const double wheel_load_N = 0.5 * StaticAxleLoad_N(*params, car);
    bool known = false;
    for (const auto& entry : c->patch_tables) known = known || entry.first == wheel_load_N;
    if (known) continue;
    c->patch_tables.emplace_back(wheel_load_N, std::make_shared<contact::ContactGeometryTable>(contact::SmoothedContactGeometry(
                                                   PatchContactGeometry(*c, params->wheelset, wheel_load_N, base_folder),
                                                   c->table_smoothing_m)));
  }
}

ContactLaw LinearContactLaw(const TrainParams& params, double axle_load_N) {
  const ContactParams& c = params.contact;
  ContactLaw law;
  law.conicity = c.geometry == ContactGeometryKind::kConical ? c.conicity : c.profile_conicity;
  law.f11_N = c.f11_N;
  law.f22_N = c.f22_N;
  law.f23_N_m = c.f23_N_m;
  law.f33_N_m2 = c.f33_N_m2;
  if (c.geometry == ContactGeometryKind::kProfiles) {
    // The centred wheelset's Kalker coefficients (per wheel) at the static wheel load.
    PNEUSHIELD_CHECK(c.geometry_table) << "PrepareContact was not called";
    const contact::ContactGeometryRow row = c.geometry_table->At(0.0);
    const contact::LinearCreepCoefficients left = RowCoefficients(row.left, 0.5 * axle_load_N, c.material);
    const contact::LinearCreepCoefficients right = RowCoefficients(row.right, 0.5 * axle_load_N, c.material);
    law.f11_N = 0.5 * (left.f11_N + right.f11_N);
    law.f22_N = 0.5 * (left.f22_N + right.f22_N);
    law.f23_N_m = 0.5 * (left.f23_N_m + right.f23_N_m);
    law.f33_N_m2 = 0.5 * (left.f33_N_m2 + right.f33_N_m2);
  }
  law.half_contact_distance_m = params.wheelset.half_gauge_m;
  law.wheel_radius_m = NominalRadius(params);
  law.gravitational_stiffness_N_per_m =
      c.gravitational_stiffness ? axle_load_N * law.conicity / params.wheelset.half_gauge_m : 0.0;
  return law;
}

std::shared_ptr<const WheelsetContact> NonlinearContact(const TrainParams& params, double axle_load_N) {
  const ContactParams& c = params.contact;
  if (!c.Nonlinear()) return nullptr;
  WheelsetContactParams w;
  w.geometry = c.smoothed_table;
  if (c.geometry == ContactGeometryKind::kProfiles && c.load_sharing == ContactLoadSharing::kPatch) {
    w.geometry.reset();
    for (const auto& [wheel_load_N, table] : c.patch_tables)
      if (wheel_load_N == 0.5 * axle_load_N) w.geometry = table;
    PNEUSHIELD_CHECK(w.geometry) << "no contact patch table for the wheel load " << 0.5 * axle_load_N
                                 << " N: PrepareContact(TrainParams*) was not called";
  }
  w.delta_r = c.geometry == ContactGeometryKind::kDeltaRTable ? c.delta_r : nullptr;
  PNEUSHIELD_CHECK(c.geometry == ContactGeometryKind::kConical || w.geometry || w.delta_r) << "PrepareContact was not called";
  w.conicity = c.conicity;
  w.flange = c.flange;
  w.half_contact_distance_m = params.wheelset.half_gauge_m;
  w.nominal_rolling_radius_m = NominalRadius(params);
  w.wheel_load_N = 0.5 * axle_load_N;
  w.creep.kind = c.CreepLaw();
  w.creep.friction_coefficient = c.friction_coefficient;
  w.creep.polach = c.polach;
  w.creep.fastsim = c.fastsim;
  w.material = c.material;
  // Profiles take each wheel's coefficients from Hertz and Kalker at its contact; without profiles the
  // linear law keeps the configured constants, a saturating law takes the nominal ellipse.
  w.coefficients_from_hertz = c.geometry == ContactGeometryKind::kProfiles || w.creep.kind != contact::CreepLawKind::kLinear;
  w.constant_coefficients = {c.f11_N, c.f22_N, c.f23_N_m, c.f33_N_m2};
  const double conicity = c.geometry == ContactGeometryKind::kConical ? c.conicity : c.profile_conicity;
  w.gravitational_stiffness_N_per_m =
      c.gravitational_stiffness ? axle_load_N * conicity / params.wheelset.half_gauge_m : 0.0;
  return std::make_shared<const WheelsetContact>(std::move(w));
}

}  // namespace pneushield::vehicle
