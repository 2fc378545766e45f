#pragma once
// Reading back what the plots draw: a stand-in for gnuplot that keeps every script it is given (and
// writes a minimal SVG), and a parser of those scripts into one PlotSpec per panel with the axis ranges,
// the key command and the geometry the script used. The scripts carry the numbers inline, so a test
// sees exactly what would be drawn.
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "pneushield/report/plot.hpp"

namespace pneushield::testing {

// Speaks the session protocol of report/plot.cpp: a `load 'script'` line per plot, then a
// `print sprintf('<marker> %d', GPVAL_ERRNO)` line answered on stderr.
inline std::filesystem::path CapturingGnuplot(const TempDir& dir, const std::filesystem::path& capture) {
  std::filesystem::create_directories(capture);
  const auto program = dir.Write("gnuplot-capture.sh", "#!/bin/sh\n"
                                                       "n=0\n"
                                                       "while IFS= read -r line; do\n"
                                                       "  case \"$line\" in\n"
                                                       "    \"load '\"*)\n"
                                                       "      script=${line#\"load '\"}; script=${script%\"'\"}\n"
                                                       "      n=$((n + 1))\n"
                                                       "      cp \"$script\" '" + capture.string() + "'/$n.gp\n"
                                                       "      out=$(sed -n \"s/^set output '\\(.*\\)'\\$/\\1/p\" \"$script\")\n"
                                                       "      printf '<svg>\\n</svg>\\n' > \"$out\";;\n"
                                                       "    \"print sprintf('\"*)\n"
                                                       "      marker=${line#\"print sprintf('\"}; marker=${marker%% *}\n"
                                                       "      printf '%s 0\\n' \"$marker\" >&2;;\n"
                                                       "  esac\n"
                                                       "done\n");
  std::filesystem::permissions(program, std::filesystem::perms::owner_all);
  return program;
}

struct CapturedPanel {
  PlotSpec spec;  // series in drawing order (faint ones first), ranges as the script set them
  bool ranges_set = false;
  std::string key;  // the `set key` line
  std::vector<std::vector<double>> third;  // per series, a third data column where there is one (heat maps)
};

struct CapturedFigure {
  std::string svg;  // file name, without the temporary-file decoration
  PlotGeometry geometry;
  std::vector<CapturedPanel> panels;
};

inline std::string Unquote(const std::string& quoted) { return std::regex_replace(quoted, std::regex("''"), "'"); }

inline CapturedFigure ParseFigure(const std::string& text) {
  CapturedFigure figure;
  std::map<std::string, std::vector<std::vector<double>>> blocks;
  std::istringstream in(text);
  std::string line, block, plot_command;
  int width = 800, height = 500, rows = 0, columns = 1;
  bool in_plot = false;
  CapturedPanel panel;
  const std::regex quoted("'((?:[^']|'')*)'");
  auto finish_plot = [&]() {
    // Elements: "$dK using ... with ... title 'T' noenhanced" or "... notitle", separated by ", \\\n".
    std::string command = plot_command.substr(5);
    std::vector<std::string> elements;
    std::size_t start = 0;
    for (;;) {
      const std::size_t at = command.find(", \\\n", start);
      elements.push_back(command.substr(start, at == std::string::npos ? std::string::npos : at - start));
      if (at == std::string::npos) break;
      start = at + 4;
    }
    for (std::string e : elements) {
      e.erase(0, e.find('$'));
      const std::string name = e.substr(0, e.find(' '));
      PlotSeries s;
      if (e.find("with boxes") != std::string::npos) s.style = PlotSeries::Style::kBars;
      else if (e.find("with linespoints") != std::string::npos) s.style = PlotSeries::Style::kLinesPoints;
      else if (e.find("with points") != std::string::npos) s.style = PlotSeries::Style::kPoints;
      else s.style = PlotSeries::Style::kLines;
      s.faint = e.find("lc rgb '#C8C8C8'") != std::string::npos;
      std::smatch m;
      if (std::regex_search(e, m, std::regex(R"( title '((?:[^']|'')*)' noenhanced)"))) s.title = Unquote(m[1].str());
      std::vector<double> third;
      for (const auto& row : blocks.at(name)) {
        s.x.push_back(row.at(0));
        s.y.push_back(row.at(1));
        if (row.size() > 2) third.push_back(row[2]);
      }
      panel.spec.series.push_back(s);
      panel.third.push_back(third);
    }
    figure.panels.push_back(panel);
    panel = CapturedPanel{};
    plot_command.clear();
  };
  while (std::getline(in, line)) {
    if (!block.empty()) {
      if (line == "EOD") {
        block.clear();
        continue;
      }
      std::istringstream values(line);
      std::vector<double> row;
      std::string v;
      while (values >> v) row.push_back(v == "NaN" ? NAN : std::stod(v));
      blocks[block].push_back(row);
      continue;
    }
    if (in_plot) {
      plot_command += line + "\n";
      in_plot = !line.empty() && line.back() == '\\';
      if (!in_plot) finish_plot();
      continue;
    }
    std::smatch m;
    if (line.rfind("set output '", 0) == 0) {
      const std::string name = std::filesystem::path(line.substr(12, line.size() - 13)).filename().string();
      figure.svg = name.substr(1, name.find(".svg.tmp.") + 3);
    } else if (std::regex_search(line, m, std::regex(R"(^set terminal svg size ([0-9]+),([0-9]+))"))) {
      width = std::stoi(m[1].str());
      height = std::stoi(m[2].str());
    } else if (std::regex_search(line, m, std::regex(R"(^set multiplot layout ([0-9]+),([0-9]+))"))) {
      rows = std::stoi(m[1].str());
      columns = std::stoi(m[2].str());
    } else if (line.size() > 8 && line[0] == '$' && line.find(" << EOD") != std::string::npos) {
      block = line.substr(0, line.find(' '));
      blocks[block];
    } else if (line.rfind("set title '", 0) == 0) {
      std::regex_search(line, m, quoted);
      panel.spec.title = Unquote(m[1].str());
    } else if (line == "set logscale x 10") {
      panel.spec.log_x = true;
    } else if (line == "set logscale y 10") {
      panel.spec.log_y = true;
    } else if (std::regex_search(line, m, std::regex(R"(^set ([xy])range \[([^:]+):([^\]]+)\])"))) {
      (m[1].str() == "x" ? panel.spec.x_range : panel.spec.y_range) = std::make_pair(std::stod(m[2].str()), std::stod(m[3].str()));
      panel.ranges_set = true;
    } else if (line.rfind("set key ", 0) == 0) {
      panel.key = line;
    } else if (line.rfind("set xtics (", 0) == 0) {
      for (auto it = std::sregex_iterator(line.begin(), line.end(), quoted); it != std::sregex_iterator(); ++it)
        panel.spec.x_tick_labels.emplace_back(0.0, Unquote((*it)[1].str()));
    } else if (std::regex_search(line, m, std::regex(R"(^set arrow from graph 0, first (\S+) to)"))) {
      panel.spec.reference_lines.push_back({std::stod(m[1].str()), ""});
    } else if (std::regex_search(line, m, std::regex(R"(^set label '((?:[^']|'')*)' noenhanced at graph 0.995, first (\S+) )"))) {
      panel.spec.reference_lines.back().label = Unquote(m[1].str());
    } else if (std::regex_search(line, m, std::regex(R"(^set label '((?:[^']|'')*)' noenhanced at first (\S+), first (\S+) )"))) {
      panel.spec.labels.push_back({std::stod(m[2].str()), std::stod(m[3].str()), Unquote(m[1].str())});
    } else if (line.rfind("plot ", 0) == 0) {
      plot_command = line + "\n";
      in_plot = !line.empty() && line.back() == '\\';
      if (!in_plot) finish_plot();
    }
  }
  figure.geometry = rows == 0 ? PlotGeometry{static_cast<double>(width), static_cast<double>(height), 12.0}
                              : PlotGeometry{static_cast<double>(width) / columns, 320.0, 12.0};
  return figure;
}

inline std::vector<CapturedFigure> CapturedFigures(const std::filesystem::path& capture) {
  std::vector<CapturedFigure> figures;
  for (int n = 1; std::filesystem::exists(capture / (std::to_string(n) + ".gp")); ++n)
    figures.push_back(ParseFigure(ReadText(capture / (std::to_string(n) + ".gp"))));
  return figures;
}

}  // namespace pneushield::testing
