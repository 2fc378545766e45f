#include "pneushield/io/data_section.hpp"

#include <cmath>
#include <filesystem>

#include "pneushield/config/json_reader.hpp"
#include "pneushield/config/key_table.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/core/parallel_for.hpp"

namespace pneushield {
namespace {

const KeyTable<PreprocessOptions>& PreprocessKeys() {
  using S = PreprocessOptions;
  static const KeyTable<S> table(
      "data.preprocess",
      {IntegerKey("phase_bins", &S::phase_bins, Within(16, 1 << 20, false, false, "must be in [16, 1048576]"),
                  "samples of the averaged loop"),
       NumberKey("transient_tolerance", &S::transient_tolerance, "–", Positive(),
                 "start-up cycles differing more than this (relative to the force's first harmonic) are dropped"),
       NumberKey("drift_warning_fraction", &S::drift_warning_fraction, "–", Positive(),
                 "a fitted stroke or force drift larger than this fraction of its amplitude is a warning"),
       IntegerKey("min_cycles", &S::min_cycles, AtLeast(2), "whole stroke cycles a record must have"),
       IntegerKey("min_samples_per_cycle", &S::min_samples_per_cycle, AtLeast(4),
                  "samples per stroke cycle a record must have"),
       NumberKey("min_explained_variance", &S::min_explained_variance, "–",
                 Within(0.0, 1.0, true, true, "must be in (0, 1)"),
                 "the stroke must be this sinusoidal (fraction of its detrended variance)"),
       NumberKey("motion_threshold", &S::motion_threshold, "–", Within(0.0, 0.1, true, false, "must be in (0, 0.1]"),
                 "where the stroke's range over a quarter period stays below this fraction of its steady "
                 "peak-to-peak, it rests; a rest at the start or end of a record is cut off before the checks "
                 "above (summary: `motion_s`, `used_s`)")},
      RuleMessage::kPathRuleGot);
  return table;
}

const KeyTable<DataSection>& DataKeys() {
  using S = DataSection;
  static const KeyTable<S> table(
      "data",
      {CustomKey<S>("files", "–", "(required)", "glob pattern(s); each must match a file",
                    "measurement CSVs, relative to the working directory"),
       CustomKey<S>("columns", "–", "header row",
                    "`[{\"column\": index or header name, \"quantity\": \"time\"/\"displacement\"/\"force\"/"
                    "\"velocity\"/\"pressure\"/\"ignore\", \"unit\": \"...\"}]`",
                    "column mapping for files without a (usable) header"),
       NumberKey<S>("force_sign", [](auto& d) -> auto& { return d.read.force_sign; }, "–",
                    Satisfies([](double x) { return x == 1.0 || x == -1.0; }, "must be 1 or -1"),
                    "-1 flips a force recorded as a reaction"),
       CustomKey<S>("preprocess", "–", "–", "see `data.preprocess`", "loop preprocessing settings")});
  return table;
}

}  // namespace

DataSection ParseDataSection(const nlohmann::json& section, const std::string& path) {
  ObjectReader r(section, path);
  DataSection data;
  data.patterns = r.StringArray("files", {});
  if (data.patterns.empty()) throw InputError(r.PathOf("files") + ": required, a glob pattern or a list of them");
  DataKeys().Read(r, &data);
  if (r.Has("columns")) {
    const auto& columns = r.Raw("columns");
    if (!columns.is_array()) r.Fail("columns", columns, "must be an array of {column, quantity, unit}");
    for (std::size_t i = 0; i < columns.size(); ++i) {
      ObjectReader c(columns[i], r.PathOf("columns") + "[" + std::to_string(i) + "]");
      ColumnMapping mapping;
      const auto& column = c.Raw("column");
      if (column.is_number_integer() && column.get<int>() >= 0) mapping.index = column.get<int>();
      else if (column.is_string() && !column.get<std::string>().empty()) mapping.name = column.get<std::string>();
      else c.Fail("column", column, "must be a 0-based column index or a header name");
      const std::string quantity = c.RequiredString("quantity");
      try {
        mapping.quantity = QuantityFromString(quantity);
      } catch (const InputError& e) {
        c.Fail("quantity", quantity, e.what());
      }
      mapping.unit = c.String("unit", "");
      if (!mapping.unit.empty()) {
        try {
          (void)UnitScaleToSI(mapping.quantity, mapping.unit);
        } catch (const InputError& e) {
          c.Fail("unit", mapping.unit, e.what());
        }
      }
      c.Finish({"column", "quantity", "unit"});
      data.read.columns.push_back(mapping);
    }
  }
  if (auto p = r.Object("preprocess")) {
    data.preprocess = PreprocessKeys().Parse(*p, data.preprocess);
    std::string why;
    if (!data.preprocess.IsValid(&why)) throw InputError(p->path() + "." + why);
  }
  DataKeys().Finish(r, data);
  DataKeys().Check(r, data);
  try {
    data.files = ExpandFileGlobs(data.patterns, std::filesystem::current_path().string());
  } catch (const InputError& e) {
    throw InputError(r.PathOf("files") + ": " + e.what());
  }
  for (auto& file : data.files) file = std::filesystem::absolute(file).lexically_normal().string();
  return data;
}

nlohmann::json ToJson(const DataSection& data) {
  nlohmann::json columns = nlohmann::json::array();
  for (const ColumnMapping& c : data.read.columns) {
    nlohmann::json entry;
    if (c.name.empty()) entry["column"] = c.index;
    else entry["column"] = c.name;
    entry["quantity"] = QuantityName(c.quantity);
    if (!c.unit.empty()) entry["unit"] = c.unit;
    columns.push_back(entry);
  }
  nlohmann::json j = DataKeys().ToJson(data);
  j["files"] = data.files;
  j["preprocess"] = PreprocessKeys().ToJson(data.preprocess);
  if (!columns.empty()) j["columns"] = columns;
  return j;
}

std::vector<KeySectionDoc> DataKeyDocs() { return {DataKeys().Docs(), PreprocessKeys().Docs()}; }

std::vector<PreprocessedLoop> LoadMeasuredLoops(const DataSection& data, int threads) {
  std::vector<PreprocessedLoop> loops(data.files.size());
  ParallelFor(static_cast<int>(data.files.size()), threads, [&](int i) {
    const std::string& file = data.files[static_cast<std::size_t>(i)];
    loops[static_cast<std::size_t>(i)] = PreprocessMeasurement(ReadMeasurementCsv(file, data.read), data.preprocess);
  });
  return loops;
}

}  // namespace pneushield
