#include "pneushield/config/experiment.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "pneushield/config/experiment_kinds.hpp"
#include "pneushield/config/json_reader.hpp"
#include "pneushield/config/key_table.hpp"
#include "pneushield/core/enum_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

constexpr EnumName<ModelFamily> kModelFamilyNames[] = {{ModelFamily::kWindshield, "windshield"},
                                                       {ModelFamily::kMaxwell, "maxwell"}};

ModelFamily ModelFamilyFromString(const std::string& name) {
  return EnumFromString(kModelFamilyNames, name, "model family", "model");
}

std::string ToString(ModelFamily family) { return EnumToString(kModelFamilyNames, family); }

namespace {

const KeyTable<SolverOptions>& SolverKeys() {
  using S = SolverOptions;
  static const KeyTable<S> table(
      "solver",
      {NumberKey("rtol", &S::rtol, "–", Within(0.0, 1e-2, true, true, "must be in (0, 0.01)"),
                 "relative tolerance of the loop integrator (explicit or BDF)"),
       NumberKey("atol_Pa", &S::atol_Pa, "Pa", Positive(),
                 "absolute tolerance of the loop integrator (state: chamber pressures minus the charge)"),
       NumberKey("pss_tolerance", &S::pss_tolerance, "–", Within(0.0, 1e-2, true, true, "must be in (0, 0.01)"),
                 "periodicity error of the returned loop, relative to the state's swing"),
       IntegerKey("max_periods", &S::max_periods, AtLeast(1.0), "periods integrated per loop before giving up"),
       EnumKey("method", &S::method, {PssMethod::kShooting, PssMethod::kCycling}, "method",
               "shooting: Newton on the period map, cycling as fallback; cycling: integrate until periodic"),
       IntegerKey("samples_per_period", &S::samples_per_period,
                  Satisfies([](double n) { return n >= 16 && std::fmod(n, 4.0) == 0.0; },
                            "must be a multiple of 4 and >= 16"),
                  "uniform loop samples for metrics and loop CSVs"),
       EnumKey("integrator", &S::integrator, {LoopIntegratorKind::kExplicit, LoopIntegratorKind::kBdf}, "integrator",
               "explicit: Dormand-Prince 5(4), handing a stiff orbit to CVODES BDF; bdf: CVODES BDF throughout")});
  return table;
}

const KeyTable<ExcitationConfig>& ExcitationKeys() {
  using S = ExcitationConfig;
  static const KeyTable<S> table(
      "excitation",
      {EnumKey("mode", &S::mode, {ExcitationMode::kLongitudinal, ExcitationMode::kYaw}, "mode",
               "longitudinal: force against stroke x; yaw: moment against angle psi, subunit i sees psi y_i (the FMU's dyaw is -psi: README \"Yaw sign\")"),
       NumberArrayKey("frequencies_Hz", &S::frequencies_Hz, "Hz", Positive(),
                      "at least one for simulate and characterize"),
       NumberArrayKey("amplitudes_m", &S::amplitudes, "m", Positive(), "longitudinal mode: stroke amplitudes")
           .OnlyWhen([](const S& e) { return e.mode == ExcitationMode::kLongitudinal; }),
       NumberArrayKey("amplitudes_rad", &S::amplitudes, "rad", Positive(), "yaw mode: rotation amplitudes")
           .OnlyWhen([](const S& e) { return e.mode == ExcitationMode::kYaw; })});
  return table;
}

const KeyTable<OutputOptions>& OutputKeys() {
  using S = OutputOptions;
  static const KeyTable<S> table(
      "output", {BoolKey("loops", &S::loops, "true: one loop CSV per condition under `loops/`"),
                 BoolKey("plots", &S::plots, "SVG plots through gnuplot (a missing gnuplot is a warning)")});
  return table;
}


// The kinds that read a module section, for its docs ("kinds fit, loops").
std::string ReaderKinds(const std::string& section) {
  std::vector<std::string> readers;
  for (const auto& k : ExperimentKindList())
    if (std::find(k.sections.begin(), k.sections.end(), section) != k.sections.end()) readers.push_back(k.name);
  PNEUSHIELD_CHECK(!readers.empty()) << "top-level section \"" << section << "\" is read by no kind";
  return (readers.size() == 1 ? "kind " : "kinds ") + Join(readers);
}

// A module section: an object kept raw for the job of its kind(s), which reads it strictly.
KeySpec<ExperimentConfig> ModuleSectionKey(const std::string& name, nlohmann::json ExperimentConfig::*member,
                                           const std::string& description) {
  KeySpec<ExperimentConfig> k =
      CustomKey<ExperimentConfig>(name, "–", "none", "an object", "read by " + ReaderKinds(name) + ": " + description);
  k.read = [name, member](ObjectReader& r, ExperimentConfig& e) {
    if (!r.Has(name)) return;
    const auto& v = r.Raw(name);
    if (!v.is_object()) r.Fail(name, v, "must be an object");
    e.*member = v;
  };
  k.write = [name, member](const ExperimentConfig& e, nlohmann::json& j) {
    if (!(e.*member).is_null()) j[name] = e.*member;
  };
  return k;
}

std::string QuotedList(const std::vector<std::string>& names) { return "`" + Join(names, "`, `") + "`"; }

const KeyTable<ExperimentConfig>& TopKeys() {
  using S = ExperimentConfig;
  static const KeyTable<S> table = [] {
    KeyTable<S> t(
        "top",
        {CustomKey<S>("kind", "–", "(required)", QuotedList(ExperimentKinds()),
                      "the job: `pneushield run` and `validate` dispatch on it (`pneushield --help` describes each)"),
         StringKey("name", &S::name, {}, "", "the default output folder `results/<name>`"),
         StringKey("description", &S::description, {}, "", "free text"),
         EnumKey("model", &S::model, {ModelFamily::kWindshield, ModelFamily::kMaxwell}, "model family",
                 "`windshield`: the pneumatic windshield; `maxwell`: the inter-car damper family (section `damper`)"),
         CustomKey<S>("windshield", "–", "–", "see `windshield`", "the windshield (model `windshield`)"),
         CustomKey<S>("damper", "–", "–", "see `damper`", "the Maxwell damper (model `maxwell`)"),
         CustomKey<S>("excitation", "–", "–", "see `excitation`", "the imposed motion"),
         CustomKey<S>("solver", "–", "–", "see `solver`", "the periodic steady-state solver"),
         CustomKey<S>("output", "–", "–", "see `output`", "what is written besides the tables"),
         CustomKey<S>("variants", "–", "none",
                      "kinds " + Join(KindsWithVariants(), " and ") +
                          " (other kinds refuse the key): `[{\"label\": \"...\", <overrides of top-level sections>, "
                          "\"set\": {\"dotted.key\": value}}]`; a grid `{\"grid\": {\"dotted.key\": [values], ...}, "
                          "\"label\": \"... {dotted.key} ...\"}` alone or as elements of the list",
                      "the overrides are merged over the base config, then each `set` entry is applied like `--set "
                      "key=value`; one sub-folder per variant plus `comparison.csv`. A grid expands in place to the "
                      "Cartesian product of its values, the first key varying slowest (docs/config-reference.md "
                      "\"Variant grids\"). `validate` lists the variants and checks each as it would run"),
         ModuleSectionKey("data", &S::data, "see `data`"),
         ModuleSectionKey("fit", &S::fit, "see `fit`"),
         ModuleSectionKey("design", &S::design, "see `design`"),
         ModuleSectionKey("explore", &S::explore, "see `explore`"),
         ModuleSectionKey("simulate", &S::simulate, "see `simulate.measurement`"),
         ModuleSectionKey("vehicle", &S::vehicle, "the train (README \"Vehicle\")"),
         ModuleSectionKey("analysis", &S::analysis, "the train's analyses, or the contact job's (docs/guide)"),
         ModuleSectionKey("contact", &S::contact, "the wheel-rail contact on its own (docs/guide/contact.md)"),
         ModuleSectionKey("uncertainty", &S::uncertainty, "see `uncertainty` (docs/guide/uncertainty.md)")});
    // Every section a kind reads is a top-level key, and every module section has a reader.
    const std::vector<std::string> keys = t.Names();
    for (const auto& k : ExperimentKindList())
      for (const auto& section : k.sections)
        PNEUSHIELD_CHECK(std::find(keys.begin(), keys.end(), section) != keys.end())
            << "kind \"" << k.name << "\" reads section \"" << section << "\", which is no top-level key";
    return t;
  }();
  return table;
}

// ---- variants: the list form and grids ------------------------------------------------------------

bool IsGridElement(const nlohmann::json& element) { return element.is_object() && element.contains("grid"); }

// The overrides of a variant (or of every variant of a grid) other than `set`: top-level sections only.
void CheckVariantOverrides(const nlohmann::json& overrides, const std::string& path) {
  const std::vector<std::string> top_keys = TopKeys().Names();
  for (auto it = overrides.begin(); it != overrides.end(); ++it)
    if (!(it.key() == "set" && it.value().is_object()) &&  // "set": {"dotted.key": value} (VariantConfig)
        (it.key() == "kind" || it.key() == "variants" ||
         std::find(top_keys.begin(), top_keys.end(), it.key()) == top_keys.end()))
      throw InputError(path + "." + it.key() + ": unknown or not overridable key");
}

// A dotted key a variant may set: no empty part, neither `kind` nor anything under `variants`.
void CheckSettableKey(const std::string& key, const std::string& path) {
  if (key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos)
    throw InputError(path + ": empty key in path");
  const std::string first = key.substr(0, key.find('.'));
  if (first == "kind" || first == "variants") throw InputError(path + ": not overridable in a variant");
}

struct GridAxis {
  std::string key;
  std::vector<nlohmann::json> values;
  std::vector<std::string> texts;  // each value's text in labels: "labels" if given, else GridValueText
};

std::vector<GridAxis> ReadGridAxes(const nlohmann::json& grid, const std::string& path) {
  std::vector<GridAxis> axes;
  auto add = [&](const std::string& key, const nlohmann::json& values, const nlohmann::json* labels) {
    const std::string where = path + "." + key;
    CheckSettableKey(key, where);
    for (const GridAxis& a : axes)
      if (a.key == key) throw InputError(where + ": grid key given twice");
    if (!values.is_array()) throw InputError(where + " = " + DescribeJson(values) + ": must be an array of values");
    if (values.empty()) throw InputError(where + " = []: must list at least one value");
    GridAxis axis{key, {}, {}};
    for (const auto& v : values) {
      axis.values.push_back(v);
      axis.texts.push_back(GridValueText(v));
    }
    if (labels) {
      if (!labels->is_array() || labels->size() != values.size())
        throw InputError(where + ": labels = " + DescribeJson(*labels) + ": must be an array of " +
                         std::to_string(values.size()) + " strings, one per value");
      for (std::size_t i = 0; i < labels->size(); ++i) {
        if (!(*labels)[i].is_string())
          throw InputError(where + ": labels[" + std::to_string(i) + "] = " + DescribeJson((*labels)[i]) +
                           ": must be a string");
        axis.texts[i] = (*labels)[i].get<std::string>();
      }
    }
    axes.push_back(std::move(axis));
  };
  if (grid.is_object()) {
    for (auto it = grid.begin(); it != grid.end(); ++it) add(it.key(), it.value(), nullptr);
  } else if (grid.is_array()) {
    for (std::size_t j = 0; j < grid.size(); ++j) {
      const std::string where = path + "[" + std::to_string(j) + "]";
      const nlohmann::json& axis = grid[j];
      if (!axis.is_object() || !axis.contains("key") || !axis["key"].is_string() || !axis.contains("values"))
        throw InputError(where + " = " + DescribeJson(axis) +
                         ": must be an object {\"key\": \"dotted.key\", \"values\": [...], \"labels\": [...] (optional)}");
      for (auto it = axis.begin(); it != axis.end(); ++it)
        if (it.key() != "key" && it.key() != "values" && it.key() != "labels")
          throw InputError(where + "." + it.key() + ": unknown key (valid here: key, values, labels)");
      add(axis["key"].get<std::string>(), axis["values"], axis.contains("labels") ? &axis["labels"] : nullptr);
    }
  } else {
    throw InputError(path + " = " + DescribeJson(grid) +
                     ": must be an object {\"dotted.key\": [values]} or an array of {\"key\", \"values\"}");
  }
  if (axes.empty()) throw InputError(path + ": a grid needs at least one key");
  return axes;
}

// One piece of a label template: literal text, or the index of the grid axis whose value goes there.
struct LabelPiece {
  std::string text;
  int axis = -1;
};

std::vector<LabelPiece> ParseLabelTemplate(const std::string& label, const std::vector<GridAxis>& axes,
                                           const std::string& path) {
  std::vector<LabelPiece> pieces;
  std::string literal;
  for (std::size_t i = 0; i < label.size(); ++i) {
    const char c = label[i];
    if ((c == '{' || c == '}') && i + 1 < label.size() && label[i + 1] == c) {  // "{{" and "}}": a brace
      literal += c;
      ++i;
      continue;
    }
    if (c == '}') throw InputError(path + " = \"" + label + "\": '}' without '{' (write }} for a brace)");
    if (c != '{') {
      literal += c;
      continue;
    }
    const std::size_t end = label.find('}', i + 1);
    if (end == std::string::npos) throw InputError(path + " = \"" + label + "\": '{' without '}' (write {{ for a brace)");
    const std::string name = label.substr(i + 1, end - i - 1);
    int axis = -1;
    std::vector<std::string> keys;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      keys.push_back(axes[a].key);
      if (axes[a].key == name) axis = static_cast<int>(a);
    }
    if (axis < 0)
      throw InputError(path + ": placeholder {" + name + "} names no grid key (grid keys: " + Join(keys) + ")");
    if (!literal.empty()) pieces.push_back({literal, -1});
    literal.clear();
    pieces.push_back({"", axis});
    i = end;
  }
  if (!literal.empty()) pieces.push_back({literal, -1});
  return pieces;
}

// The variants of one grid element (`{"grid": ..., "label": ..., "set": {...}, <section overrides>}`),
// the first axis varying slowest.
std::vector<Variant> ExpandGrid(const nlohmann::json& element, const std::string& path, VariantGrid* record) {
  const std::vector<GridAxis> axes = ReadGridAxes(element["grid"], path + ".grid");
  nlohmann::json common = element;
  common.erase("grid");
  common.erase("label");
  CheckVariantOverrides(common, path);
  nlohmann::json common_set = common.contains("set") ? common["set"] : nlohmann::json::object();
  for (auto it = common_set.begin(); it != common_set.end(); ++it) {
    CheckSettableKey(it.key(), path + ".set." + it.key());
    for (const GridAxis& a : axes)
      if (a.key == it.key()) throw InputError(path + ".set." + it.key() + ": also a grid key (give it in one place)");
  }
  std::vector<LabelPiece> pieces;
  if (element.contains("label")) {
    if (!element["label"].is_string())
      throw InputError(path + ".label = " + DescribeJson(element["label"]) + ": must be a string (a label template)");
    pieces = ParseLabelTemplate(element["label"].get<std::string>(), axes, path + ".label");
  } else {
    for (std::size_t a = 0; a < axes.size(); ++a) {  // "key=value, key=value"
      pieces.push_back({(a ? ", " : "") + axes[a].key + "=", -1});
      pieces.push_back({"", static_cast<int>(a)});
    }
  }
  record->path = path + ".grid";
  for (const GridAxis& a : axes) record->keys.push_back(a.key);

  std::vector<Variant> out;
  std::vector<std::size_t> index(axes.size(), 0);
  for (;;) {
    Variant v;
    for (const LabelPiece& piece : pieces)
      v.label += piece.axis < 0 ? piece.text : axes[static_cast<std::size_t>(piece.axis)].texts[index[static_cast<std::size_t>(piece.axis)]];
    v.overrides = common;
    v.overrides["set"] = common_set;
    for (std::size_t a = 0; a < axes.size(); ++a) v.overrides["set"][axes[a].key] = axes[a].values[index[a]];
    out.push_back(std::move(v));
    // Odometer: the last axis turns fastest.
    std::size_t a = axes.size();
    while (a > 0 && ++index[a - 1] == axes[a - 1].values.size()) index[--a] = 0;
    if (a == 0) break;
  }
  return out;
}

// `variants`: a list of variants and grids, or one grid object; grids expand in place.
void ExpandVariants(const nlohmann::json& variants, ExperimentConfig* e) {
  const bool single_grid = IsGridElement(variants);
  if (!variants.is_array() && !single_grid)
    throw InputError("variants = " + DescribeJson(variants) +
                     ": must be an array of {label, ...overrides} (or of grids), or a grid {\"grid\": ..., \"label\": ...}");
  std::vector<std::string> origin;  // per variant: the grid it came from ("" for a listed variant)
  const std::size_t count = single_grid ? 1 : variants.size();
  for (std::size_t i = 0; i < count; ++i) {
    const nlohmann::json& element = single_grid ? variants : variants[i];
    const std::string path = single_grid ? std::string("variants") : "variants[" + std::to_string(i) + "]";
    if (IsGridElement(element)) {
      VariantGrid record;
      for (Variant& v : ExpandGrid(element, path, &record)) {
        e->variants.push_back(std::move(v));
        origin.push_back(record.path);
      }
      e->variant_grids.push_back(std::move(record));
      continue;
    }
    if (!element.is_object() || !element.contains("label") || !element["label"].is_string())
      throw InputError(path + ": must be an object with a string label (or a grid: {\"grid\": ...})");
    Variant v;
    v.label = element["label"].get<std::string>();
    v.overrides = element;
    v.overrides.erase("label");
    CheckVariantOverrides(v.overrides, path);
    e->variants.push_back(std::move(v));
    origin.push_back("");
  }
  // A grid whose label template leaves out a key labels several variants alike: refused here, where
  // the grid is named (listed variants keep the checks of their jobs).
  for (std::size_t i = 0; i < e->variants.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (e->variants[i].label == e->variants[j].label && !(origin[i].empty() && origin[j].empty())) {
        const std::string& grid = origin[i].empty() ? origin[j] : origin[i];
        throw InputError(grid.substr(0, grid.size() - 5) + ".label: two variants are labelled \"" + e->variants[i].label +
                         "\" (variants " + std::to_string(j) + " and " + std::to_string(i) +
                         " of the expanded list); the label must name every grid key that varies");
      }
}

}  // namespace

std::string GridValueText(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer()) return value.dump();
  if (value.is_number_float()) return FormatNumber(value.get<double>());
  return value.dump();
}

SolverOptions ParseSolver(const nlohmann::json& section, const std::string& path) {
  ObjectReader r(section, path);
  const SolverOptions o = SolverKeys().Parse(r, SolverOptions{});
  std::string why;
  if (!o.IsValid(&why)) {
    if (why.rfind("solver.", 0) == 0) why = path + "." + why.substr(7);
    throw InputError(why);
  }
  return o;
}

ExcitationConfig ParseExcitation(const nlohmann::json& section, const std::string& path) {
  ObjectReader r(section, path);
  ExcitationConfig e;
  ExcitationKeys().Read(r, &e);
  // The other mode's amplitude key is a mistake worth naming, not just an unknown key.
  const bool yaw = e.mode == ExcitationMode::kYaw;
  if (yaw && r.Has("amplitudes_m"))
    r.Fail("amplitudes_m", r.Raw("amplitudes_m"), "yaw mode takes rotation amplitudes: use excitation.amplitudes_rad");
  if (!yaw && r.Has("amplitudes_rad"))
    r.Fail("amplitudes_rad", r.Raw("amplitudes_rad"),
           "longitudinal mode takes stroke amplitudes: use excitation.amplitudes_m");
  ExcitationKeys().Finish(r, e);
  ExcitationKeys().Check(r, e);
  return e;
}

OutputOptions ParseOutput(const nlohmann::json& section, const std::string& path) {
  ObjectReader r(section, path);
  return OutputKeys().Parse(r, OutputOptions{});
}

nlohmann::json ToJson(const SolverOptions& o) { return SolverKeys().ToJson(o); }
nlohmann::json ToJson(const ExcitationConfig& e) { return ExcitationKeys().ToJson(e); }
nlohmann::json ToJson(const OutputOptions& o) { return OutputKeys().ToJson(o); }
std::vector<KeySectionDoc> ExperimentKeyDocs() {
  std::vector<KeySectionDoc> docs = {TopKeys().Docs()};
  for (auto& section : ModelKeyDocs()) docs.push_back(std::move(section));
  for (const auto& section : {ExcitationKeys().Docs(), SolverKeys().Docs(), OutputKeys().Docs()}) docs.push_back(section);
  return docs;
}

Device ExperimentConfig::MakeDevice() const {
  if (model == ModelFamily::kMaxwell) return Device(damper);
  return Device(windshield, excitation.mode);
}

nlohmann::json ExperimentConfig::Resolved() const {
  nlohmann::json j = TopKeys().ToJson(*this);  // name, description, model and the module sections given
  j["kind"] = kind;
  // Only when given: resolved configs without them stay as they were.
  if (name.empty()) j.erase("name");
  if (description.empty()) j.erase("description");
  j["windshield"] = ToJson(windshield);
  j["damper"] = ToJson(damper);
  j["excitation"] = ToJson(excitation);
  j["solver"] = ToJson(solver);
  j["output"] = ToJson(output);
  if (!variants.empty()) {
    j["variants"] = nlohmann::json::array();
    for (const auto& v : variants) {
      nlohmann::json entry = v.overrides;
      entry["label"] = v.label;
      j["variants"].push_back(entry);
    }
  }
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

nlohmann::json VariantConfig(const ExperimentConfig& base, const Variant& variant) {
  nlohmann::json merged = base.raw;
  merged.erase("variants");
  nlohmann::json patch = variant.overrides;
  const nlohmann::json set = patch.contains("set") ? patch["set"] : nlohmann::json::object();
  patch.erase("set");
  merged.merge_patch(patch);
  for (auto it = set.begin(); it != set.end(); ++it) {
    if (it.key() == "kind" || it.key().rfind("variants", 0) == 0)
      throw InputError("set." + it.key() + ": not overridable in a variant");
    ApplyOverride(&merged, it.key() + "=" + it.value().dump());
  }
  return merged;
}

ExperimentConfig ParseExperiment(const nlohmann::json& config, const std::filesystem::path& source) {
  ObjectReader top(config, "");
  ExperimentConfig e;
  e.raw = config;
  e.source = source;
  e.kind = top.RequiredString("kind");
  const ExperimentKind* kind = FindExperimentKind(e.kind);
  if (!kind) top.Fail("kind", e.kind, "unknown kind (valid: " + Join(ExperimentKinds()) + ")");
  TopKeys().Read(top, &e);

  // Excitation first: the windshield's rules depend on the mode.
  if (top.Has("excitation")) e.excitation = ParseExcitation(top.Raw("excitation"), "excitation");
  if (top.Has("windshield")) e.windshield = ParseWindshield(top.Raw("windshield"), "windshield");
  std::string why;
  if (!e.windshield.IsValid(e.excitation.mode, &why)) throw InputError(why);
  if (top.Has("damper")) e.damper = ParseDamper(top.Raw("damper"), "damper");
  if (top.Has("solver")) e.solver = ParseSolver(top.Raw("solver"), "solver");
  if (top.Has("output")) e.output = ParseOutput(top.Raw("output"), "output");
  if (top.Has("variants")) {
    const auto& list = top.Raw("variants");
    if (!kind->takes_variants)
      throw InputError("variants: kind \"" + e.kind + "\" does not use variants (kinds that do: " +
                       Join(KindsWithVariants()) + ")");
    ExpandVariants(list, &e);
  }
  TopKeys().Finish(top, e);

  if (kind->needs_excitation_grid) {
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

namespace {

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open config file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

template <typename Json>
Json ParseJsonText(const std::string& text, const std::string& where) {
  try {
    return Json::parse(text);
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
    throw InputError(where + ":" + std::to_string(line) + ":" + std::to_string(column) + ": invalid JSON (" +
                     (colon == std::string::npos ? what : what.substr(colon)) + ")");
  }
}

// `grid` (an object) in the array form, its keys in the order `ordered` (the same object read with
// nlohmann::ordered_json) has them.
nlohmann::json GridInWrittenOrder(const nlohmann::json& grid, const nlohmann::ordered_json& ordered) {
  nlohmann::json axes = nlohmann::json::array();
  for (auto it = ordered.begin(); it != ordered.end(); ++it)
    axes.push_back({{"key", it.key()}, {"values", grid.at(it.key())}});
  return axes;
}

}  // namespace

nlohmann::json ReadJsonFile(const std::filesystem::path& file) {
  return ParseJsonText<nlohmann::json>(ReadText(file), file.string());
}

nlohmann::json ParseExperimentText(const std::string& text, const std::string& where) {
  nlohmann::json config = ParseJsonText<nlohmann::json>(text, where);
  // Only a grid object of several keys has an order to lose; every other config is the plain parse.
  auto ordered_grid = [](const nlohmann::json& element) {
    return element.is_object() && element.contains("grid") && element["grid"].is_object() && element["grid"].size() > 1;
  };
  if (!config.is_object() || !config.contains("variants")) return config;
  nlohmann::json& variants = config["variants"];
  bool any = ordered_grid(variants);
  if (variants.is_array())
    for (const auto& element : variants) any = any || ordered_grid(element);
  if (!any) return config;
  const nlohmann::ordered_json written = ParseJsonText<nlohmann::ordered_json>(text, where)["variants"];
  if (ordered_grid(variants)) variants["grid"] = GridInWrittenOrder(variants["grid"], written["grid"]);
  if (variants.is_array())
    for (std::size_t i = 0; i < variants.size(); ++i)
      if (ordered_grid(variants[i])) variants[i]["grid"] = GridInWrittenOrder(variants[i]["grid"], written[i]["grid"]);
  return config;
}

ExperimentConfig LoadExperiment(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  nlohmann::json config = ParseExperimentText(ReadText(file), file.string());
  for (const auto& assignment : overrides) ApplyOverride(&config, assignment);
  try {
    return ParseExperiment(config, file);
  } catch (const InputError& error) {
    throw InputError(file.string() + ": " + error.what());
  }
}

}  // namespace pneushield
