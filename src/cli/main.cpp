// pneushield command line: parses arguments and dispatches; no logic of its own.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "pneushield/app/config_keys.hpp"
#include "pneushield/app/fmu_commands.hpp"
#include "pneushield/app/job_kinds.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/app/ride_command.hpp"
#include "pneushield/build_info.hpp"
#include "pneushield/core/error.hpp"

namespace {

using pneushield::RunContext;

struct CommonOptions {
  std::string config;
  std::string out;
  std::vector<std::string> sets;
  int threads = 1;
  std::string progress = "auto";
  std::string shard;
};

void AddCommon(CLI::App* command, CommonOptions* o, bool config_required) {
  auto* config = command->add_option("--config,-c", o->config, "experiment config (JSON)");
  if (config_required) config->required();
  command->add_option("--out,-o", o->out, "output folder (default: results/<config name>)");
  // One value per --set (repeat the option for more), so positional files may follow it.
  command->add_option("--set", o->sets, "override a config key: key.path=value (JSON value); repeatable")
      ->take_all()
      ->allow_extra_args(false);
  command->add_option("--threads,-j", o->threads, "worker threads")->check(CLI::Range(1, 1024));
  command->add_option("--progress", o->progress, "progress on stderr: auto (bar on a terminal), jsonl, quiet")
      ->check(CLI::IsMember({"auto", "jsonl", "quiet"}));
}

std::filesystem::path DefaultOut(const CommonOptions& o, const pneushield::ExperimentConfig* config) {
  if (!o.out.empty()) return o.out;
  std::string stem = config && !config->name.empty() ? config->name : std::filesystem::path(o.config).stem().string();
  if (stem.empty()) stem = "run";
  return std::filesystem::path("results") / stem;
}

RunContext MakeContext(const std::string& command, const CommonOptions& o, const std::vector<std::string>& argv,
                       const std::filesystem::path& out) {
  RunContext context;
  context.command = command;
  context.arguments = argv;
  context.out_dir = out;
  context.threads = o.threads;
  context.progress = pneushield::ProgressModeFromString(o.progress);
  if (!o.shard.empty()) context.shard = o.shard;
  return context;
}

// A kind's module sections are validated when its job starts; their errors name the config file like
// the common sections' errors do.
int RunWithConfigErrors(const pneushield::ExperimentConfig& config, const RunContext& context) {
  try {
    return pneushield::RunExperiment(config, context);
  } catch (const pneushield::InputError& error) {
    const std::string message = error.what();
    std::vector<std::string> sections = pneushield::FindJobKind(config.kind).sections;
    sections.insert(sections.end(), {"output", "excitation", "variants"});
    for (const std::string& prefix : sections) {
      if (!config.source.empty() && message.rfind(prefix, 0) == 0 && message.size() > prefix.size() &&
          (message[prefix.size()] == '.' || message[prefix.size()] == ':' || message[prefix.size()] == ' ' ||
           message[prefix.size()] == '['))
        throw pneushield::InputError(config.source.string() + ": " + message);
    }
    throw;
  }
}

// `validate`: one line per variant (grids expanded), its label and what it changes, in the form --set
// takes: the section overrides, then the `set` entries, grid keys in the order written.
void PrintVariants(const pneushield::ExperimentConfig& config, std::ostream& out) {
  if (config.variants.empty()) return;
  std::vector<std::string> written_order;
  for (const auto& grid : config.variant_grids)
    for (const auto& key : grid.keys)
      if (std::find(written_order.begin(), written_order.end(), key) == written_order.end()) written_order.push_back(key);
  out << "  " << config.variants.size() << " variant" << (config.variants.size() == 1 ? "" : "s") << ":\n";
  for (const auto& v : config.variants) {
    std::vector<std::string> settings;
    for (const auto& item : v.overrides.items())
      if (item.key() != "set") settings.push_back(item.key() + "=" + item.value().dump());
    if (v.overrides.contains("set")) {
      const nlohmann::json& set = v.overrides["set"];
      for (const auto& key : written_order)
        if (set.contains(key)) settings.push_back(key + "=" + set[key].dump());
      for (const auto& item : set.items())
        if (std::find(written_order.begin(), written_order.end(), item.key()) == written_order.end())
          settings.push_back(item.key() + "=" + item.value().dump());
    }
    out << "    " << v.label << ": " << (settings.empty() ? std::string("(the base config)") : pneushield::Join(settings, ", "))
        << "\n";
  }
}

pneushield::ExperimentConfig Load(const CommonOptions& o, const std::string& forced_kind) {
  std::vector<std::string> sets = o.sets;
  if (!forced_kind.empty()) {
    const auto raw = pneushield::ReadJsonFile(o.config);
    const auto& kinds = pneushield::ExperimentKinds();
    if (raw.is_object() && raw.contains("kind") &&
        (!raw["kind"].is_string() || std::find(kinds.begin(), kinds.end(), raw["kind"].get<std::string>()) == kinds.end()))
      return pneushield::LoadExperiment(o.config, sets);  // reports the invalid kind
    if (raw.is_object() && raw.contains("kind") && raw["kind"] != forced_kind)
      std::cerr << "note: " << o.config << " has kind " << raw["kind"].dump() << "; running it as \"" << forced_kind
                << "\"\n";
    sets.insert(sets.begin(), "kind=\"" + forced_kind + "\"");
  }
  return pneushield::LoadExperiment(o.config, sets);
}

int Main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);
  CLI::App app{"pneushield: pneumatic vibration-damping windshield between train car bodies - model, fit, design"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("pneushield ") + pneushield::build_info::kVersion);

  // One subcommand per job kind (app/job_kinds.hpp), in registry order; kinds that also take data
  // files as arguments (loops) come after the config-only ones.
  std::vector<CommonOptions> options(pneushield::JobKinds().size() + 8);
  std::size_t k = 0;
  struct KindCommand {
    const pneushield::JobKind* kind;
    CLI::App* command;
    CommonOptions* options;
    std::vector<std::string> files;
    std::deque<bool> flags;  // one per kind.flags entry (CLI11 binds a bool&)
  };
  std::vector<KindCommand> kind_commands;
  kind_commands.reserve(pneushield::JobKinds().size());
  for (const bool with_files : {false, true}) {
    for (const auto& kind : pneushield::JobKinds()) {
      if (kind.files_key.empty() == with_files) continue;
      kind_commands.push_back({&kind, app.add_subcommand(kind.name, kind.help), &options[k++], {}, {}});
      KindCommand& c = kind_commands.back();
      AddCommon(c.command, c.options, !with_files);
      if (with_files) c.command->add_option("files", c.files, kind.files_help);
      if (kind.shardable) c.command->add_option("--shard", c.options->shard, "evaluate slice i of N (i/N, 0-based)");
      c.flags.assign(kind.flags.size(), false);
      for (std::size_t f = 0; f < kind.flags.size(); ++f) c.command->add_flag(kind.flags[f].name, c.flags[f], kind.flags[f].help);
    }
  }

  CLI::App* ride = app.add_subcommand("ride", "ride comfort of line-test acceleration CSVs (Sperling per 5-s window, RMS, spectra)");
  CommonOptions ride_options;
  std::vector<std::string> ride_files;
  ride->add_option("files", ride_files, "acceleration CSV files (a time column and acceleration channels)")->required();
  ride->add_option("--out,-o", ride_options.out, "output folder")->required();
  ride->add_option("--set", ride_options.sets, "data.columns=[...] or output.plots=false (JSON value)")->take_all();

  CLI::App* run = app.add_subcommand("run", "run any experiment config (dispatch on its kind)");
  CommonOptions* run_options = &options[k++];
  AddCommon(run, run_options, false);
  std::string run_file;
  run->add_option("experiment", run_file, "experiment config (JSON)");
  run->add_option("--shard", run_options->shard, "explore: evaluate slice i of N");

  CLI::App* validate = app.add_subcommand("validate", "check a config and print what it would run");
  CommonOptions* validate_options = &options[k++];
  AddCommon(validate, validate_options, false);
  std::string validate_file;
  validate->add_option("experiment", validate_file, "experiment config (JSON)");

  CLI::App* merge = app.add_subcommand("merge", "merge explore shards into one results table");
  CommonOptions* merge_options = &options[k++];
  merge->add_option("--out,-o", merge_options->out, "output folder")->required();
  std::vector<std::string> shard_dirs;
  merge->add_option("shards", shard_dirs, "shard output folders")->required();

  CLI::App* reproduce = app.add_subcommand("reproduce", "re-run a finished run's resolved config and compare tables");
  CommonOptions* reproduce_options = &options[k++];
  std::string reproduce_dir;
  reproduce->add_option("run_dir", reproduce_dir, "output folder of a finished run")->required();
  reproduce->add_option("--out,-o", reproduce_options->out, "folder for the re-run (default: <run_dir>.reproduced)");
  reproduce->add_option("--threads,-j", reproduce_options->threads, "worker threads")->check(CLI::Range(1, 1024));

  CLI::App* export_fmu = app.add_subcommand("export-fmu", "export the configured windshield or damper as an FMI 2.0 FMU (Co-Simulation, Model Exchange or both)");
  CommonOptions* export_fmu_options = &options[k++];
  std::string export_fmu_interface = "cs";
  export_fmu->add_option("--interface", export_fmu_interface, "FMI interface: cs (Co-Simulation, default), me (Model Exchange) or both (one archive)")
      ->check(CLI::IsMember({"cs", "me", "both"}));
  export_fmu->add_option("--config,-c", export_fmu_options->config, "experiment config (JSON)")->required();
  export_fmu->add_option("--out,-o", export_fmu_options->out, "FMU file to write (NAME.fmu)")->required();
  export_fmu->add_option("--set", export_fmu_options->sets, "override a config key: key.path=value (JSON value)")->take_all();
  CLI::App* fmu_check = app.add_subcommand("fmu-check", "validate an FMU's model description (and that its binary loads)");
  std::string fmu_check_file;
  fmu_check->add_option("fmu", fmu_check_file, "FMU file")->required();

  CLI::App* version = app.add_subcommand("version", "print version, commit and library versions");

  CLI::App* config_keys = app.add_subcommand("config-keys", "print the config-key tables (Markdown) from the code's key declarations");
  std::vector<std::string> config_key_sections;
  std::string config_keys_update, config_keys_check;
  config_keys->add_option("sections", config_key_sections, "sections to print (default: all), e.g. solver data.preprocess");
  config_keys->add_option("--update", config_keys_update, "rewrite the tables after each <!-- config-keys SECTION --> line of this Markdown file");
  config_keys->add_option("--check", config_keys_check, "exit 1 when this Markdown file's tables differ from the code");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? 0 : pneushield::kExitBadInput;
  }

  if (version->parsed()) {
    std::cout << "pneushield " << pneushield::build_info::kVersion << " (commit " << pneushield::build_info::GitCommit()
              << ")\n";
    return 0;
  }
  for (auto& c : kind_commands) {
    if (!c.command->parsed()) continue;
    const pneushield::JobKind& kind = *c.kind;
    CommonOptions* o = c.options;
    for (std::size_t f = 0; f < kind.flags.size(); ++f)
      if (c.flags[f]) o->sets.push_back(kind.flags[f].assignment);
    if (!kind.files_key.empty() && o->config.empty()) {
      // Data files as arguments: a config of this kind with the files under files_key.
      if (c.files.empty()) throw pneushield::InputError(kind.name + ": give measurement CSV files or --config FILE");
      if (o->out.empty()) throw pneushield::InputError(kind.name + ": --out DIR is required with CSV files");
      nlohmann::json raw = {{"kind", kind.name}};
      pneushield::ApplyOverride(&raw, kind.files_key + "=" + nlohmann::json(c.files).dump());
      for (const auto& assignment : o->sets) pneushield::ApplyOverride(&raw, assignment);
      const auto config = pneushield::ParseExperiment(raw);
      return RunWithConfigErrors(config, MakeContext(kind.name, *o, args, o->out));
    }
    if (!c.files.empty()) throw pneushield::InputError(kind.name + ": give either --config or CSV files, not both");
    const auto config = Load(*o, kind.name);
    return RunWithConfigErrors(config, MakeContext(kind.name, *o, args, DefaultOut(*o, &config)));
  }
  if (ride->parsed()) {
    nlohmann::json raw = {{"data", nlohmann::json::object()}};
    for (const auto& assignment : ride_options.sets) pneushield::ApplyOverride(&raw, assignment);
    for (const auto& item : raw.items())
      if (item.key() != "data" && item.key() != "output")
        throw pneushield::InputError("ride: --set " + item.key() + ".*: only data.columns and output.plots apply");
    const std::vector<std::filesystem::path> files(ride_files.begin(), ride_files.end());
    return pneushield::RunRideCommand(files, raw["data"], MakeContext("ride", ride_options, args, ride_options.out),
                                      raw.value("output", nlohmann::json::object()));
  }
  if (run->parsed() || validate->parsed()) {
    CommonOptions* o = run->parsed() ? run_options : validate_options;
    const std::string& positional = run->parsed() ? run_file : validate_file;
    if (!positional.empty() && !o->config.empty() && positional != o->config)
      throw pneushield::InputError("give the experiment either as an argument or with --config, not both");
    if (o->config.empty()) o->config = positional;
    if (o->config.empty()) throw pneushield::InputError(std::string(run->parsed() ? "run" : "validate") + ": no experiment config given");
    const auto config = Load(*o, "");
    if (validate->parsed()) {
      try {
        pneushield::ValidateExperiment(config);
      } catch (const pneushield::InputError& error) {
        throw pneushield::InputError(config.source.string() + ": " + error.what());
      }
      std::cout << o->config << ": valid " << config.kind << " experiment";
      if (!config.name.empty()) std::cout << " '" << config.name << "'";
      std::cout << " (" << pneushield::ToString(config.model) << " model";
      if (!config.excitation.frequencies_Hz.empty())
        std::cout << ", " << config.excitation.frequencies_Hz.size() << " frequencies x "
                  << config.excitation.amplitudes.size() << " amplitudes";
      std::cout << ")\n";
      PrintVariants(config, std::cout);
      return 0;
    }
    return RunWithConfigErrors(config, MakeContext("run", *o, args, DefaultOut(*o, &config)));
  }
  if (merge->parsed()) {
    std::vector<std::filesystem::path> dirs(shard_dirs.begin(), shard_dirs.end());
    return pneushield::RunMergeCommand(dirs, MakeContext("merge", *merge_options, args, merge_options->out));
  }
  if (reproduce->parsed()) {
    std::filesystem::path out = reproduce_options->out.empty()
                                    ? std::filesystem::path(reproduce_dir + ".reproduced")
                                    : std::filesystem::path(reproduce_options->out);
    return pneushield::RunReproduceCommand(reproduce_dir, MakeContext("reproduce", *reproduce_options, args, out));
  }
  if (export_fmu->parsed()) {
    const auto config = Load(*export_fmu_options, "");
    return pneushield::RunExportFmuCommand(config, MakeContext("export-fmu", *export_fmu_options, args, export_fmu_options->out),
                                           pneushield::fmi::FmuInterfaceFromString(export_fmu_interface));
  }
  if (fmu_check->parsed()) return pneushield::RunFmuCheckCommand(fmu_check_file, std::cout);
  if (config_keys->parsed())
    return pneushield::RunConfigKeysCommand(config_key_sections, config_keys_update, config_keys_check, std::cout);
  return pneushield::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const pneushield::InputError& error) {
    std::cerr << "error: " << error.what() << "\n";
    return pneushield::kExitBadInput;
  } catch (const pneushield::NumericalError& error) {
    std::cerr << "error: did not converge: " << error.what() << "\n";
    return pneushield::kExitNotConverged;
  } catch (const std::exception& error) {
    std::cerr << "internal error: " << error.what() << "\n";
    return pneushield::kExitInternal;
  }
}
