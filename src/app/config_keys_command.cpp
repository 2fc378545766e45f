#include "pneushield/app/config_keys.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "pneushield/config/experiment.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/design/design_config.hpp"
#include "pneushield/design/target.hpp"
#include "pneushield/explore/explore.hpp"
#include "pneushield/fit/fit_config.hpp"
#include "pneushield/io/data_section.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/vehicle/contact_config.hpp"
#include "pneushield/vehicle/train_config.hpp"

namespace pneushield {
namespace {

std::string ReadText(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

const KeySectionDoc* FindSection(const std::vector<KeySectionDoc>& sections, const std::string& path) {
  for (const auto& s : sections)
    if (s.path == path) return &s;
  return nullptr;
}

std::string SectionList(const std::vector<KeySectionDoc>& sections) {
  std::string list;
  for (const auto& s : sections) list += (list.empty() ? "" : ", ") + s.path;
  return list;
}

}  // namespace

std::vector<KeySectionDoc> ConfigKeySections() {
  std::vector<KeySectionDoc> all;
  for (auto part : {ExperimentKeyDocs(), SimulateKeyDocs(), DataKeyDocs(), DesignKeyDocs(), TargetKeyDocs(), ExploreKeyDocs(),
                    FitKeyDocs(), vehicle::VehicleKeyDocs(), VehicleAnalysisKeyDocs(), ContactJobKeyDocs(),
                    UncertaintyJobKeyDocs()})
    for (auto& section : part) all.push_back(std::move(section));
  return all;
}

std::string UnknownConfigKeyReason(const std::string& kind, const std::string& dotted_key) {
  // The sections this kind reads, by path ("" for the top level); a section declared for one kind
  // ("analysis (kind contact)") stands in for the plain one of that path.
  std::map<std::string, std::vector<std::string>> keys_of;
  std::set<std::string> kind_specific;
  const std::string kind_suffix = " (kind " + kind + ")";
  for (const KeySectionDoc& s : ConfigKeySections()) {
    std::string path = s.path == "top" ? "" : s.path;
    const std::size_t paren = path.find(" (kind ");
    if (paren != std::string::npos) {
      if (path.substr(paren) != kind_suffix) continue;
      path = path.substr(0, paren);
      keys_of[path].clear();
      kind_specific.insert(path);
    } else if (kind_specific.count(path)) {
      continue;
    }
    for (const KeyDoc& k : s.keys) keys_of[path].push_back(k.name);
  }
  // Module sections other kinds read are no keys of this kind.
  const ExperimentKind* declared = FindExperimentKind(kind);
  std::set<std::string> foreign;
  for (const ExperimentKind& k : ExperimentKindList())
    for (const std::string& section : k.sections)
      if (!declared || std::find(declared->sections.begin(), declared->sections.end(), section) == declared->sections.end())
        foreign.insert(section);

  std::string path;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = dotted_key.find('.', start);
    const std::string part = dotted_key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const std::string here = path.empty() ? part : path + "." + part;
    const auto section = keys_of.find(path);
    if (section == keys_of.end()) return "";  // inside a key whose content the tables do not declare
    const std::vector<std::string>& keys = section->second;
    if (std::find(keys.begin(), keys.end(), part) == keys.end())
      return "unknown key" + (path.empty() ? std::string() : " of section " + path) + " (valid here: " + Join(keys) + ")";
    if (path.empty() && foreign.count(part)) return "section " + part + " is not read by kind \"" + kind + "\"";
    if (dot == std::string::npos) return "";
    path = here;
    start = dot + 1;
  }
}

void CheckVariantGridKeys(const ExperimentConfig& config) {
  for (const VariantGrid& grid : config.variant_grids)
    for (const std::string& key : grid.keys) {
      const std::string reason = UnknownConfigKeyReason(config.kind, key);
      if (!reason.empty()) throw InputError(grid.path + "." + key + ": " + reason);
    }
}

std::string ConfigKeysMarker(const std::string& path) { return "<!-- config-keys " + path + " -->"; }

std::string UpdateConfigKeyTables(const std::string& markdown) {
  const std::vector<KeySectionDoc> sections = ConfigKeySections();
  const std::string prefix = "<!-- config-keys ";
  std::string out;
  std::istringstream in(markdown);
  std::string line;
  bool in_table = false;  // skipping the old table after a marker
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (in_table) {
      if (!line.empty() && line[0] == '|') continue;
      in_table = false;
    }
    out += line + "\n";
    if (line.rfind(prefix, 0) != 0) continue;
    const std::size_t end = line.find(" -->", prefix.size());
    const std::string path = line.substr(prefix.size(), end == std::string::npos ? std::string::npos : end - prefix.size());
    const KeySectionDoc* section = FindSection(sections, path);
    if (!section)
      throw InputError("line " + std::to_string(line_number) + ": " + line + ": no such config section (declared: " +
                       SectionList(sections) + ")");
    out += KeyTableMarkdown(*section);
    in_table = true;
  }
  if (!markdown.empty() && markdown.back() != '\n') out.pop_back();
  return out;
}

std::vector<std::string> SectionsWithoutMarker(const std::string& markdown) {
  std::vector<std::string> missing;
  for (const auto& s : ConfigKeySections())
    if (markdown.find(ConfigKeysMarker(s.path) + "\n") == std::string::npos) missing.push_back(s.path);
  return missing;
}

int RunConfigKeysCommand(const std::vector<std::string>& paths, const std::string& update_file,
                         const std::string& check_file, std::ostream& out) {
  const std::vector<KeySectionDoc> sections = ConfigKeySections();
  if (!check_file.empty()) {
    const std::string text = ReadText(check_file);
    const std::vector<std::string> missing = SectionsWithoutMarker(text);
    if (!missing.empty()) {
      out << check_file << ": no table for " << Join(missing) << " (add a line " << ConfigKeysMarker(missing[0])
          << ")\n";
      return 1;
    }
    if (UpdateConfigKeyTables(text) != text) {
      out << check_file << ": config-key tables differ from the code (run pneushield config-keys --update "
          << check_file << ")\n";
      return 1;
    }
    out << check_file << ": config-key tables match the code\n";
    return 0;
  }
  if (!update_file.empty()) {
    const std::string text = ReadText(update_file);
    const std::string updated = UpdateConfigKeyTables(text);
    if (updated != text) {
      std::ofstream file(update_file, std::ios::binary | std::ios::trunc);
      file << updated;
      if (!file) throw InputError(update_file + ": cannot write");
    }
    out << update_file << ": " << (updated == text ? "up to date" : "tables rewritten") << "\n";
    return 0;
  }
  std::vector<const KeySectionDoc*> chosen;
  for (const auto& path : paths) {
    const KeySectionDoc* section = FindSection(sections, path);
    if (!section) throw InputError("config-keys " + path + ": no such config section (declared: " + SectionList(sections) + ")");
    chosen.push_back(section);
  }
  if (paths.empty())
    for (const auto& s : sections) chosen.push_back(&s);
  for (std::size_t i = 0; i < chosen.size(); ++i)
    out << (i ? "\n" : "") << "### `" << chosen[i]->path << "`\n" << KeyTableMarkdown(*chosen[i]);
  return 0;
}

}  // namespace pneushield
