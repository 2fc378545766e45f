#include "pneushield/app/run_context.hpp"

#include <cctype>
#include <iostream>

#include "pneushield/core/error.hpp"
#include "pneushield/report/plot.hpp"
#include "pneushield/report/provenance.hpp"

namespace pneushield {

void WriteRunRecords(const OutputDirectory& out, const RunContext& context, const nlohmann::json& resolved_config,
                     const std::vector<std::string>& data_files, std::optional<std::uint64_t> seed) {
  out.WriteJson("config.resolved.json", resolved_config);
  RunInfo info;
  info.command = context.command;
  info.arguments = context.arguments;
  info.resolved_config = resolved_config;
  info.data_files = data_files;
  info.seed = seed;
  info.started = context.started;
  info.finished = std::chrono::system_clock::now();
  info.threads = context.threads;
  out.WriteJson("provenance.json", MakeProvenance(info));
}

namespace {
std::filesystem::path PreparePlotPath(const OutputDirectory& out, const std::string& name) {
  const std::filesystem::path path = out.File(name);
  std::filesystem::create_directories(path.parent_path());
  return path;
}
}  // namespace

void PlotCollector::Record(const std::string& name, const std::optional<std::string>& warning) {
  if (warning) warnings_.push_back(*warning);
  else written_.push_back(name);
}

void PlotCollector::Plot(const std::string& name, const PlotSpec& spec) {
  if (enabled_) Record(name, RenderPlot(spec, PreparePlotPath(out_, name)));
}

void PlotCollector::Panels(const std::string& name, const std::vector<PlotSpec>& panels, const std::string& title,
                           int columns) {
  if (enabled_) Record(name, RenderPanels(panels, title, PreparePlotPath(out_, name), columns));
}

void PlotCollector::Heatmap(const std::string& name, const HeatmapSpec& spec) {
  if (enabled_) Record(name, RenderHeatmap(spec, PreparePlotPath(out_, name)));
}

std::ostream& LogStream(const RunContext& context) { return context.log ? *context.log : std::cout; }

std::string Slug(const std::string& label) {
  std::string out;
  for (char ch : label) {
    if (std::isalnum(static_cast<unsigned char>(ch))) out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    else if (!out.empty() && out.back() != '-') out += '-';
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "variant" : out;
}

}  // namespace pneushield
