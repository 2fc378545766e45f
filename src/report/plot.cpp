#include "pneushield/report/plot.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "pneushield/core/error.hpp"

extern char** environ;

namespace pneushield {
namespace fs = std::filesystem;

namespace {

constexpr auto kGnuplotTimeout = std::chrono::seconds(120);
constexpr std::size_t kMaxStderr = 4000;
// Okabe-Ito: distinguishable with colour-vision deficiencies and in greyscale print.
const char* const kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];

// ---- locating gnuplot -------------------------------------------------------------------------

bool IsExecutableFile(const std::string& path) {
  std::error_code ec;
  return ::access(path.c_str(), X_OK) == 0 && fs::is_regular_file(path, ec);
}

std::optional<std::string> Resolve(const std::string& program) {
  if (program.find('/') != std::string::npos) {
    return IsExecutableFile(program) ? std::optional<std::string>(program) : std::nullopt;
  }
  const char* path_env = std::getenv("PATH");
  std::stringstream dirs(path_env ? path_env : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
    if (IsExecutableFile(candidate)) return candidate;
  }
  return std::nullopt;
}

// Cached per requested program, so the PATH search runs once per process in normal use while tests
// can still switch PNEUSHIELD_GNUPLOT between cases.
std::optional<std::string> FindGnuplot() {
  const char* env = std::getenv("PNEUSHIELD_GNUPLOT");
  const std::string wanted = env && *env ? env : "gnuplot";
  static std::mutex mutex;
  static std::map<std::string, std::optional<std::string>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(wanted);
  if (it == cache.end()) it = cache.emplace(wanted, Resolve(wanted)).first;
  return it->second;
}

// ---- running gnuplot --------------------------------------------------------------------------

struct ProcessResult {
  bool ok = false;
  std::string error;  // why not ok: stderr, or the spawn / wait failure
};

void SetNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

// Runs program on a script file holding `input` and collects stderr. The script goes through a
// temporary file rather than stdin: gnuplot reads a non-file stdin a byte at a time, which made a
// plot with a few thousand points take seconds.
ProcessResult RunWithInput(const std::string& program, const std::string& input) {
  ProcessResult result;
  std::string script_path = (fs::temp_directory_path() / "pneushield-plot-XXXXXX").string();
  const int script_fd = ::mkstemp(script_path.data());
  if (script_fd < 0) {
    result.error = std::string("cannot create a temporary gnuplot script: ") + std::strerror(errno);
    return result;
  }
  std::size_t written = 0;
  while (written < input.size()) {
    const ssize_t n = ::write(script_fd, input.data() + written, input.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  ::close(script_fd);
  struct ScriptRemover {
    std::string path;
    ~ScriptRemover() { ::unlink(path.c_str()); }
  } remover{script_path};
  if (written != input.size()) {
    result.error = "cannot write the temporary gnuplot script " + script_path;
    return result;
  }
  int err_fds[2];
  if (::pipe2(err_fds, O_CLOEXEC) != 0) {
    result.error = std::string("pipe: ") + std::strerror(errno);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, err_fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  std::string argv0 = program;
  char* argv[] = {argv0.data(), script_path.data(), nullptr};
  pid_t pid = -1;
  const int spawn_rc = ::posix_spawn(&pid, program.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(err_fds[1]);
  if (spawn_rc != 0) {
    ::close(err_fds[0]);
    result.error = "cannot start " + program + ": " + std::strerror(spawn_rc);
    return result;
  }
  const int err_fd = err_fds[0];
  SetNonBlocking(err_fd);
  std::string errors;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + kGnuplotTimeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd fds[1] = {{err_fd, POLLIN, 0}};
    const int n = ::poll(fds, 1, static_cast<int>(left.count()));
    if (n < 0 && errno != EINTR) break;
    if (n <= 0) continue;
    char buffer[4096];
    const ssize_t got = ::read(err_fd, buffer, sizeof buffer);
    if (got > 0 && errors.size() < kMaxStderr) errors.append(buffer, static_cast<std::size_t>(got));
    if (got == 0 || (got < 0 && errno != EAGAIN && errno != EINTR)) break;
  }
  ::close(err_fd);

  int status = 0;
  pid_t waited;
  do {
    waited = ::waitpid(pid, &status, 0);
  } while (waited < 0 && errno == EINTR);
  if (errors.size() > kMaxStderr) errors.resize(kMaxStderr);
  while (!errors.empty() && std::isspace(static_cast<unsigned char>(errors.back()))) errors.pop_back();
  if (timed_out) {
    result.error = "gnuplot timed out after " + std::to_string(kGnuplotTimeout.count()) + " s";
  } else if (waited < 0) {
    // Only when the application reaps children itself (SIGCHLD ignored); the SVG check decides.
    result.ok = true;
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    result.ok = true;
  } else {
    result.error = errors.empty() ? "gnuplot exited with status " + std::to_string(status) : errors;
  }
  return result;
}

// ---- script generation ------------------------------------------------------------------------

// Single-quoted gnuplot string: only '' is special and nothing is expanded. Control characters
// would end the command line, so they become spaces.
std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string Number(double v) { return std::isfinite(v) ? FormatNumber(v) : "NaN"; }

class Script {
 public:
  Script(int width, int height, const fs::path& output) {
    out_ << "set terminal svg size " << width << "," << height
         << " dynamic enhanced font 'Helvetica,12' background rgb 'white'\n"
         << "set encoding utf8\n"
         << "set output " << Quote(output.string()) << "\n";
  }

  // Defines a datablock and returns its name.
  std::string Data(const std::vector<const std::vector<double>*>& columns) {
    const std::string name = "$d" + std::to_string(blocks_++);
    out_ << name << " << EOD\n";
    for (std::size_t i = 0; i < columns.front()->size(); ++i) {
      for (std::size_t c = 0; c < columns.size(); ++c) out_ << (c ? " " : "") << Number((*columns[c])[i]);
      out_ << "\n";
    }
    out_ << "EOD\n";
    return name;
  }

  // Per-plot settings, all set explicitly so that multiplot panels do not inherit each other's.
  void Axes(const std::string& title, const std::string& x_label, const std::string& y_label, bool log_x,
            bool log_y) {
    out_ << "set title " << Quote(title) << "\n"
         << "set xlabel " << Quote(x_label) << "\n"
         << "set ylabel " << Quote(y_label) << "\n"
         << "unset logscale\n"
         << "set offsets 0, 0, 0, 0\n";
    // Log axes would otherwise round out to whole decades, wasting most of the frame.
    out_ << (log_x ? "set logscale x 10\nset autoscale xfix\n" : "set autoscale x\n");
    out_ << (log_y ? "set logscale y 10\nset autoscale yfix\n" : "set autoscale y\n");
    out_ << "set grid xtics ytics mxtics mytics lc rgb '#E0E0E0' lw 0.5, lc rgb '#F0F0F0' lw 0.5\n"
         << "set mxtics\nset mytics\n"
         << "set border lc rgb '#404040'\n";
  }

  std::ostream& raw() { return out_; }
  std::string str() const { return out_.str() + "unset multiplot\nunset output\n"; }

 private:
  std::ostringstream out_;
  int blocks_ = 0;
};

// Appends the data and plot command of one spec. False when it has nothing to draw.
bool AppendPlot(Script* script, const PlotSpec& spec) {
  struct Element {
    const PlotSeries* series;
    std::string block;
  };
  std::vector<Element> elements;
  // Faint series first so they lie beneath the highlighted ones.
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& s : spec.series) {
      PNEUSHIELD_CHECK(s.x.size() == s.y.size())
          << "plot series '" << s.title << "': " << s.x.size() << " x values, " << s.y.size() << " y values";
      if (s.faint != (pass == 0) || s.x.empty()) continue;
      elements.push_back({&s, script->Data({&s.x, &s.y})});
    }
  }
  if (elements.empty()) return false;
  int keyed = 0;
  for (const auto& e : elements) keyed += !e.series->faint && !e.series->title.empty();
  script->Axes(spec.title, spec.x_label, spec.y_label, spec.log_x, spec.log_y);
  // A long key would cover the data inside the frame.
  script->raw() << (keyed > 4 ? "set key outside right top" : "set key top left") << " noenhanced\n";

  std::ostream& out = script->raw();
  out << "plot ";
  int next_color = 0;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const PlotSeries& s = *elements[i].series;
    out << (i ? ", \\\n     " : "") << elements[i].block << " using 1:2 with ";
    const bool points = s.style != PlotSeries::Style::kLines;
    switch (s.style) {
      case PlotSeries::Style::kLines: out << "lines"; break;
      case PlotSeries::Style::kPoints: out << "points"; break;
      case PlotSeries::Style::kLinesPoints: out << "linespoints"; break;
    }
    if (s.faint) {
      out << " lc rgb '#C8C8C8' lw 0.5" << (points ? " pt 7 ps 0.3" : "") << " notitle";
      continue;
    }
    const int color = s.color_index >= 0 ? s.color_index : next_color++;
    out << " lc rgb '" << kPalette[color % kPaletteSize] << "' lw 1.5" << (points ? " pt 7 ps 0.7" : "");
    if (s.title.empty()) {
      out << " notitle";
    } else {
      out << " title " << Quote(s.title) << " noenhanced";
    }
  }
  out << "\n";
  return true;
}

std::string PlotName(const fs::path& svg_path) { return svg_path.filename().string(); }

std::atomic<unsigned long> g_temp_counter{0};

// Runs the script (which writes to `temp`), checks the SVG, then renames it into place.
std::optional<std::string> Render(const fs::path& svg_path, const fs::path& temp, const std::string& script) {
  const std::string name = PlotName(svg_path);
  const auto gnuplot = FindGnuplot();
  if (!gnuplot) return "gnuplot not found: plot " + name + " skipped";
  std::error_code ec;
  const ProcessResult run = RunWithInput(*gnuplot, script);
  std::string svg;
  if (run.ok) {
    std::ifstream in(temp, std::ios::binary);
    std::ostringstream contents;
    if (in) contents << in.rdbuf();
    svg = contents.str();
  }
  if (!run.ok || svg.find("<svg") == std::string::npos || svg.find("</svg>") == std::string::npos) {
    fs::remove(temp, ec);
    return "plot " + name + ": gnuplot failed: " + (run.ok ? "no complete SVG written" : run.error);
  }
  // Same durability as WriteFileAtomically: data on disk before the rename publishes it.
  const int fd = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  if (::rename(temp.c_str(), svg_path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    fs::remove(temp, ec);
    return "plot " + name + ": cannot write '" + svg_path.string() + "': " + why;
  }
  return std::nullopt;
}

fs::path TempPath(const fs::path& svg_path) {
  const fs::path dir = svg_path.has_parent_path() ? svg_path.parent_path() : fs::path(".");
  return dir / ("." + PlotName(svg_path) + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(g_temp_counter.fetch_add(1)));
}

}  // namespace

std::optional<std::string> RenderPlot(const PlotSpec& spec, const fs::path& svg_path) {
  const fs::path temp = TempPath(svg_path);
  Script script(800, 500, temp);
  if (!AppendPlot(&script, spec)) return "plot " + PlotName(svg_path) + ": no data, skipped";
  return Render(svg_path, temp, script.str());
}

std::optional<std::string> RenderHeatmap(const HeatmapSpec& spec, const fs::path& svg_path) {
  PNEUSHIELD_CHECK(spec.x.size() == spec.y.size() && spec.x.size() == spec.z.size())
      << "heatmap sizes x " << spec.x.size() << ", y " << spec.y.size() << ", z " << spec.z.size();
  if (spec.x.empty()) return "plot " + PlotName(svg_path) + ": no data, skipped";
  const fs::path temp = TempPath(svg_path);
  Script script(800, 600, temp);
  const std::string block = script.Data({&spec.x, &spec.y, &spec.z});
  script.Axes(spec.title, spec.x_label, spec.y_label, spec.log_x, spec.log_y);
  // Viridis stops: perceptually uniform and readable for colour-vision deficiencies.
  script.raw() << "set palette defined (0 '#440154', 1 '#3B528B', 2 '#21908C', 3 '#5DC963', 4 '#FDE725')\n"
               << "set cblabel " << Quote(spec.z_label) << "\n"
               << "set colorbox\n"
               // Tight range plus a small margin so edge points are not clipped by the frame.
               << "set autoscale fix\n"
               << "set offsets graph 0.03, graph 0.03, graph 0.03, graph 0.03\n"
               << "plot " << block << " using 1:2:3 with points pt 5 ps 1.2 lc palette notitle\n";
  return Render(svg_path, temp, script.str());
}

std::optional<std::string> RenderPanels(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const fs::path& svg_path) {
  if (panels.empty()) return "plot " + PlotName(svg_path) + ": no panels, skipped";
  const fs::path temp = TempPath(svg_path);
  const int height = 320 * static_cast<int>(panels.size()) + (title.empty() ? 0 : 40);
  Script script(800, height, temp);
  script.raw() << "set multiplot layout " << panels.size() << ",1 title " << Quote(title)
               << " font 'Helvetica,14'\n";
  bool any = false;
  for (const auto& panel : panels) {
    const bool drawn = AppendPlot(&script, panel);
    if (!drawn) script.raw() << "set multiplot next\n";  // keep the slot so panels stay aligned
    any = any || drawn;
  }
  if (!any) return "plot " + PlotName(svg_path) + ": no data, skipped";
  return Render(svg_path, temp, script.str());
}

}  // namespace pneushield
