#include "pneushield/config/experiment.hpp"

#include <fstream>
#include <sstream>

#include "pneushield/config/json_reader.hpp"
#include "pneushield/core/enum_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

const std::vector<std::string> kKinds = {"simulate", "characterize", "loops", "fit", "design", "explore", "vehicle"};
// The kinds that run `variants`; every other kind refuses the key rather than ignore it.
const std::vector<std::string> kKindsWithVariants = {"characterize", "vehicle"};
const std::vector<std::string> kTopKeys = {"kind",  "name",   "description", "model",  "windshield", "damper",
                                           "excitation", "solver", "output", "variants", "data",   "fit",
                                           "design", "explore", "simulate", "vehicle", "analysis"};

void CheckPositiveList(const std::string& path, const std::vector<double>& values, bool allow_empty) {
  if (values.empty() && !allow_empty) throw InputError(path + " = []: must list at least one value");
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!(values[i] > 0.0))
      throw InputError(path + "[" + std::to_string(i) + "] = " + FormatNumber(values[i]) + ": must be > 0");
}

}  // namespace

const std::vector<std::string>& ExperimentKinds() { return kKinds; }
const std::vector<std::string>& KindsWithVariants() { return kKindsWithVariants; }

constexpr EnumName<ModelFamily> kModelFamilyNames[] = {{ModelFamily::kWindshield, "windshield"},
                                                       {ModelFamily::kMaxwell, "maxwell"}};

ModelFamily ModelFamilyFromString(const std::string& name) {
  return EnumFromString(kModelFamilyNames, name, "model family", "model");
}

std::string ToString(ModelFamily family) { return EnumToString(kModelFamilyNames, family); }

SubunitParams ParseSubunit(const nlohmann::json& section, const std::string& path, const SubunitParams& base) {
  ObjectReader r(section, path);
  SubunitParams p = base;
  p.main_volume_m3 = r.Number("main_volume_m3", p.main_volume_m3);
  p.aux_volume_m3 = r.Number("aux_volume_m3", p.aux_volume_m3);
  p.effective_area_m2 = r.Number("effective_area_m2", p.effective_area_m2);
  p.effective_area_slope_m = r.Number("effective_area_slope_m", p.effective_area_slope_m);
  p.orifice_diameter_m = r.Number("orifice_diameter_m", p.orifice_diameter_m);
  p.discharge_coefficient = r.Number("discharge_coefficient", p.discharge_coefficient);
  p.polytropic_exponent = r.Number("polytropic_exponent", p.polytropic_exponent);
  p.charge_gauge_pressure_Pa = r.Number("charge_gauge_pressure_Pa", p.charge_gauge_pressure_Pa);
  p.laminar_pressure_ratio = r.Number("laminar_pressure_ratio", p.laminar_pressure_ratio);
  p.refill_time_constant_s = r.Number("refill_time_constant_s", p.refill_time_constant_s);
  r.Finish({"main_volume_m3", "aux_volume_m3", "effective_area_m2", "effective_area_slope_m", "orifice_diameter_m",
            "discharge_coefficient", "polytropic_exponent", "charge_gauge_pressure_Pa", "laminar_pressure_ratio",
            "refill_time_constant_s"});
  std::string why;
  if (!p.IsValid(&why)) {
    // IsValid names keys under windshield.subunit; re-root them at this section's path.
    const std::string prefix = "windshield.subunit.";
    if (why.rfind(prefix, 0) == 0) why = path + "." + why.substr(prefix.size());
    throw InputError(why);
  }
  return p;
}

MaxwellDamperParams ParseDamper(const nlohmann::json& section, const std::string& path,
                                const MaxwellDamperParams& base) {
  ObjectReader r(section, path);
  MaxwellDamperParams p = base;
  const bool has_table = r.Has("force_velocity_table");
  std::string default_law = ToString(p.law);
  if (!r.Has("law")) {
    if (has_table) default_law = "table";
    else if (r.Has("blowoff_velocity_m_per_s") || r.Has("post_blowoff_damping_Ns_per_m")) default_law = "bilinear";
    else if (r.Has("damping_Ns_per_m")) default_law = "linear";
  }
  const std::string law = r.String("law", default_law);
  try {
    p.law = DamperLawFromString(law);
  } catch (const InputError&) {
    r.Fail("law", law, "unknown damper law (valid: linear, bilinear, table)");
  }
  p.series_stiffness_N_per_m = r.Number("series_stiffness_N_per_m", p.series_stiffness_N_per_m);
  p.damping_Ns_per_m = r.Number("damping_Ns_per_m", p.damping_Ns_per_m);
  p.blowoff_velocity_m_per_s = r.Number("blowoff_velocity_m_per_s", p.blowoff_velocity_m_per_s);
  p.post_blowoff_damping_Ns_per_m = r.Number("post_blowoff_damping_Ns_per_m", p.post_blowoff_damping_Ns_per_m);
  if (has_table) {
    const auto& table = r.Raw("force_velocity_table");
    if (!table.is_array()) r.Fail("force_velocity_table", table, "must be an array of [velocity_m_per_s, force_N] pairs");
    p.force_velocity_table.clear();
    for (std::size_t i = 0; i < table.size(); ++i) {
      const auto& row = table[i];
      if (!row.is_array() || row.size() != 2 || !row[0].is_number() || !row[1].is_number())
        throw InputError(r.PathOf("force_velocity_table") + "[" + std::to_string(i) + "] = " + DescribeJson(row) +
                         ": must be a [velocity_m_per_s, force_N] pair");
      p.force_velocity_table.emplace_back(row[0].get<double>(), row[1].get<double>());
    }
  }
  r.Finish({"law", "series_stiffness_N_per_m", "damping_Ns_per_m", "blowoff_velocity_m_per_s",
            "post_blowoff_damping_Ns_per_m", "force_velocity_table"});
  std::string why;
  if (!p.IsValid(&why)) {
    if (why.rfind("damper.", 0) == 0) why = path + "." + why.substr(7);
    throw InputError(why);
  }
  return p;
}

SolverOptions ParseSolver(const nlohmann::json& section, const std::string& path) {
  ObjectReader r(section, path);
  SolverOptions o;
  o.rtol = r.Number("rtol", o.rtol);
  o.atol_Pa = r.Number("atol_Pa", o.atol_Pa);
  o.pss_tolerance = r.Number("pss_tolerance", o.pss_tolerance);
  o.max_periods = r.Integer("max_periods", o.max_periods);
  o.samples_per_period = r.Integer("samples_per_period", o.samples_per_period);
  const std::string method = r.String("method", ToString(o.method));
  if (method != "shooting" && method != "cycling") r.Fail("method", method, "unknown method (valid: shooting, cycling)");
  o.method = PssMethodFromString(method);
  r.Finish({"rtol", "atol_Pa", "pss_tolerance", "max_periods", "method", "samples_per_period"});
  std::string why;
  if (!o.IsValid(&why)) {
    if (why.rfind("solver.", 0) == 0) why = path + "." + why.substr(7);
    throw InputError(why);
  }
  return o;
}

nlohmann::json ToJson(const SubunitParams& p) {
  return {{"main_volume_m3", p.main_volume_m3},
          {"aux_volume_m3", p.aux_volume_m3},
          {"effective_area_m2", p.effective_area_m2},
          {"effective_area_slope_m", p.effective_area_slope_m},
          {"orifice_diameter_m", p.orifice_diameter_m},
          {"discharge_coefficient", p.discharge_coefficient},
          {"polytropic_exponent", p.polytropic_exponent},
          {"charge_gauge_pressure_Pa", p.charge_gauge_pressure_Pa},
          {"laminar_pressure_ratio", p.laminar_pressure_ratio},
          {"refill_time_constant_s", p.refill_time_constant_s}};
}

nlohmann::json ToJson(const MaxwellDamperParams& p) {
  nlohmann::json j = {{"law", ToString(p.law)},
                      {"series_stiffness_N_per_m", p.series_stiffness_N_per_m},
                      {"damping_Ns_per_m", p.damping_Ns_per_m},
                      {"blowoff_velocity_m_per_s", p.blowoff_velocity_m_per_s},
                      {"post_blowoff_damping_Ns_per_m", p.post_blowoff_damping_Ns_per_m}};
  if (p.law == DamperLaw::kTable) {
    j["force_velocity_table"] = nlohmann::json::array();
    for (const auto& [v, f] : p.force_velocity_table) j["force_velocity_table"].push_back({v, f});
  }
  return j;
}

nlohmann::json ToJson(const SolverOptions& o) {
  return {{"rtol", o.rtol},
          {"atol_Pa", o.atol_Pa},
          {"pss_tolerance", o.pss_tolerance},
          {"max_periods", o.max_periods},
          {"method", ToString(o.method)},
          {"samples_per_period", o.samples_per_period}};
}

Device ExperimentConfig::MakeDevice() const {
  if (model == ModelFamily::kMaxwell) return Device(damper);
  return Device(windshield, excitation.mode);
}

nlohmann::json ExperimentConfig::Resolved() const {
  nlohmann::json j;
  j["kind"] = kind;
  if (!name.empty()) j["name"] = name;
  if (!description.empty()) j["description"] = description;
  j["model"] = ToString(model);
  j["windshield"] = {{"subunit_count", windshield.subunit_count},
                     {"subunit_lateral_positions_m", windshield.subunit_lateral_positions_m},
                     {"subunit", ToJson(windshield.subunit)},
                     {"ambient", {{"pressure_Pa", windshield.ambient.pressure_Pa},
                                  {"temperature_K", windshield.ambient.temperature_K}}}};
  // Only when given: resolved configs without heights stay as they were.
  if (!windshield.subunit_vertical_positions_m.empty())
    j["windshield"]["subunit_vertical_positions_m"] = windshield.subunit_vertical_positions_m;
  j["damper"] = ToJson(damper);
  j["excitation"] = {{"mode", ToString(excitation.mode)}, {"frequencies_Hz", excitation.frequencies_Hz}};
  j["excitation"][excitation.mode == ExcitationMode::kYaw ? "amplitudes_rad" : "amplitudes_m"] = excitation.amplitudes;
  j["solver"] = ToJson(solver);
  j["output"] = {{"loops", output.loops}, {"plots", output.plots}};
  if (!variants.empty()) {
    j["variants"] = nlohmann::json::array();
    for (const auto& v : variants) {
      nlohmann::json entry = v.overrides;
      entry["label"] = v.label;
      j["variants"].push_back(entry);
    }
  }
  if (!data.is_null()) j["data"] = data;
  if (!fit.is_null()) j["fit"] = fit;
  if (!design.is_null()) j["design"] = design;
  if (!explore.is_null()) j["explore"] = explore;
  if (!simulate.is_null()) j["simulate"] = simulate;
  if (!vehicle.is_null()) j["vehicle"] = vehicle;
  if (!analysis.is_null()) j["analysis"] = analysis;
  return j;
}

void ApplyOverride(nlohmann::json* config, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected key.path=value");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    value = text;  // a bare word is a string
  }
  nlohmann::json* node = config;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw InputError("--set " + assignment + ": empty key in path");
    if (!node->is_object()) {
      if (node->is_null()) *node = nlohmann::json::object();
      else throw InputError("--set " + assignment + ": '" + key.substr(0, start ? start - 1 : 0) + "' is not an object");
    }
    if (dot == std::string::npos) {
      (*node)[part] = value;
      return;
    }
    node = &(*node)[part];
    start = dot + 1;
  }
}

ExperimentConfig ParseExperiment(const nlohmann::json& config, const std::filesystem::path& source) {
  ObjectReader top(config, "");
  ExperimentConfig e;
  e.raw = config;
  e.source = source;
  e.kind = top.RequiredString("kind");
  if (std::find(kKinds.begin(), kKinds.end(), e.kind) == kKinds.end())
    top.Fail("kind", e.kind, "unknown kind (valid: " + Join(kKinds) + ")");
  e.name = top.String("name", "");
  e.description = top.String("description", "");
  const std::string model = top.String("model", "windshield");
  if (model != "windshield" && model != "maxwell") top.Fail("model", model, "unknown model family (valid: windshield, maxwell)");
  e.model = ModelFamilyFromString(model);

  // Excitation first: the windshield's rules depend on the mode.
  if (auto ex = top.Object("excitation")) {
    const std::string mode = ex->String("mode", "longitudinal");
    if (mode != "longitudinal" && mode != "yaw") ex->Fail("mode", mode, "unknown mode (valid: longitudinal, yaw)");
    e.excitation.mode = ExcitationModeFromString(mode);
    e.excitation.frequencies_Hz = ex->NumberArray("frequencies_Hz", {});
    const bool yaw = e.excitation.mode == ExcitationMode::kYaw;
    if (yaw && ex->Has("amplitudes_m"))
      ex->Fail("amplitudes_m", ex->Raw("amplitudes_m"),
               "yaw mode takes rotation amplitudes: use excitation.amplitudes_rad");
    if (!yaw && ex->Has("amplitudes_rad"))
      ex->Fail("amplitudes_rad", ex->Raw("amplitudes_rad"),
               "longitudinal mode takes stroke amplitudes: use excitation.amplitudes_m");
    const std::string amp_key = yaw ? "amplitudes_rad" : "amplitudes_m";
    e.excitation.amplitudes = ex->NumberArray(amp_key, {});
    ex->Finish({"mode", "frequencies_Hz", amp_key});
    CheckPositiveList(ex->PathOf("frequencies_Hz"), e.excitation.frequencies_Hz, true);
    CheckPositiveList(ex->PathOf(amp_key), e.excitation.amplitudes, true);
  }
  if (auto w = top.Object("windshield")) {
    e.windshield.subunit_count = w->Integer("subunit_count", 1);
    e.windshield.subunit_lateral_positions_m = w->NumberArray("subunit_lateral_positions_m", {});
    e.windshield.subunit_vertical_positions_m = w->NumberArray("subunit_vertical_positions_m", {});
    if (w->Has("subunit")) e.windshield.subunit = ParseSubunit(w->Raw("subunit"), w->PathOf("subunit"));
    if (auto a = w->Object("ambient")) {
      e.windshield.ambient.pressure_Pa = a->Number("pressure_Pa", e.windshield.ambient.pressure_Pa);
      e.windshield.ambient.temperature_K = a->Number("temperature_K", e.windshield.ambient.temperature_K);
      a->Finish({"pressure_Pa", "temperature_K"});
    }
    w->Finish({"subunit_count", "subunit_lateral_positions_m", "subunit_vertical_positions_m", "subunit", "ambient"});
  }
  std::string why;
  if (!e.windshield.IsValid(e.excitation.mode, &why)) throw InputError(why);
  if (top.Has("damper")) e.damper = ParseDamper(top.Raw("damper"), "damper");
  if (top.Has("solver")) e.solver = ParseSolver(top.Raw("solver"), "solver");
  if (auto o = top.Object("output")) {
    e.output.loops = o->Bool("loops", e.output.loops);
    e.output.plots = o->Bool("plots", e.output.plots);
    o->Finish({"loops", "plots"});
  }
  if (top.Has("variants")) {
    const auto& list = top.Raw("variants");
    if (std::find(kKindsWithVariants.begin(), kKindsWithVariants.end(), e.kind) == kKindsWithVariants.end())
      throw InputError("variants: kind \"" + e.kind + "\" does not use variants (kinds that do: " +
                       Join(kKindsWithVariants) + ")");
    if (!list.is_array()) top.Fail("variants", list, "must be an array of {label, ...overrides}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = "variants[" + std::to_string(i) + "]";
      if (!list[i].is_object() || !list[i].contains("label") || !list[i]["label"].is_string())
        throw InputError(path + ": must be an object with a string label");
      Variant v;
      v.label = list[i]["label"].get<std::string>();
      v.overrides = list[i];
      v.overrides.erase("label");
      for (auto it = v.overrides.begin(); it != v.overrides.end(); ++it)
        if (!(it.key() == "set" && it.value().is_object()) &&  // "set": {"dotted.key": value} (vehicle)
            (it.key() == "kind" || it.key() == "variants" ||
            std::find(kTopKeys.begin(), kTopKeys.end(), it.key()) == kTopKeys.end()))
          throw InputError(path + "." + it.key() + ": unknown or not overridable key");
      e.variants.push_back(std::move(v));
    }
  }
  for (const char* section : {"data", "fit", "design", "explore", "simulate", "vehicle", "analysis"}) {
    if (!top.Has(section)) continue;
    const auto& v = top.Raw(section);
    if (!v.is_object()) top.Fail(section, v, "must be an object");
    if (std::string(section) == "data") e.data = v;
    if (std::string(section) == "fit") e.fit = v;
    if (std::string(section) == "design") e.design = v;
    if (std::string(section) == "explore") e.explore = v;
    if (std::string(section) == "simulate") e.simulate = v;
    if (std::string(section) == "vehicle") e.vehicle = v;
    if (std::string(section) == "analysis") e.analysis = v;
  }
  top.Finish(kTopKeys);

  if (e.kind == "characterize" || e.kind == "simulate") {
    if (e.excitation.frequencies_Hz.empty())
      throw InputError("excitation.frequencies_Hz = []: must list at least one frequency for kind \"" + e.kind + "\"");
    if (e.excitation.amplitudes.empty())
      throw InputError(std::string("excitation.") +
                       (e.excitation.mode == ExcitationMode::kYaw ? "amplitudes_rad" : "amplitudes_m") +
                       " = []: must list at least one amplitude for kind \"" + e.kind + "\"");
  }
  if (e.model == ModelFamily::kMaxwell && e.excitation.mode == ExcitationMode::kYaw)
    throw InputError("excitation.mode = \"yaw\": the maxwell model is a longitudinal damper");
  // Building the model checks cross-field rules (e.g. absolute charge pressure).
  (void)e.MakeDevice();
  return e;
}

nlohmann::json ReadJsonFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open config file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& error) {
    // Turn the byte offset into line:column.
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < error.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = error.what();
    const auto colon = what.find("syntax error");
    throw InputError(file.string() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": invalid JSON (" +
                     (colon == std::string::npos ? what : what.substr(colon)) + ")");
  }
}

ExperimentConfig LoadExperiment(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  nlohmann::json config = ReadJsonFile(file);
  for (const auto& assignment : overrides) ApplyOverride(&config, assignment);
  try {
    return ParseExperiment(config, file);
  } catch (const InputError& error) {
    throw InputError(file.string() + ": " + error.what());
  }
}

}  // namespace pneushield
