#include "pneushield/report/plot.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
#include <tuple>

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

// The one way text reaches gnuplot: a quoted string that is never enhanced-text markup, so names from
// user data ("design_replace_intercar_damper", "x^2 {a}") show as written.
std::string Text(const std::string& text) { return Quote(text) + " noenhanced"; }

// ---- running gnuplot --------------------------------------------------------------------------

struct ProcessResult {
  bool ok = false;
  std::string error;  // why not ok: gnuplot's error messages, or the spawn / wait failure
};

void SetNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

// Writes `text` to a new temporary file; its path, or an error text in *error.
std::optional<std::string> WriteTempScript(const std::string& text, std::string* error) {
  std::string path = (fs::temp_directory_path() / "pneushield-plot-XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd < 0) {
    *error = std::string("cannot create a temporary gnuplot script: ") + std::strerror(errno);
    return std::nullopt;
  }
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (written != text.size()) {
    ::unlink(path.c_str());
    *error = "cannot write the temporary gnuplot script " + path;
    return std::nullopt;
  }
  return path;
}

// One gnuplot process kept for the whole run: starting gnuplot costs more than drawing most plots.
// Each plot is a script file that the session `load`s; a marker printed after it, carrying
// GPVAL_ERRNO, tells when gnuplot is done and whether the script failed. Scripts go through files:
// gnuplot reads a non-file stdin a byte at a time, which made a plot of a few thousand points take
// seconds. Commands go over a socket so that a gnuplot that died cannot raise SIGPIPE here.
class GnuplotSession {
 public:
  explicit GnuplotSession(std::string program) : program_(std::move(program)) {}
  GnuplotSession(const GnuplotSession&) = delete;
  GnuplotSession& operator=(const GnuplotSession&) = delete;
  ~GnuplotSession() { Stop(false); }

  const std::string& program() const { return program_; }

  ProcessResult Run(const std::string& script) {
    ProcessResult result;
    std::string error;
    const auto script_path = WriteTempScript(script, &error);
    if (!script_path) {
      result.error = error;
      return result;
    }
    struct ScriptRemover {
      std::string path;
      ~ScriptRemover() { ::unlink(path.c_str()); }
    } remover{*script_path};
    if (pid_ < 0 && !Start(&result.error)) return result;
    const std::string marker = "@@pneushield-plot-done-" + std::to_string(++runs_) + "@@";
    // The output is closed outside the script too, so a failed script leaves no file open.
    const std::string commands = "reset errors\nload " + Quote(*script_path) + "\nunset multiplot\nunset output\n" +
                                 "print sprintf('" + marker + " %d', GPVAL_ERRNO)\n";
    if (!Send(commands)) {
      result.error = "gnuplot exited: " + Drain();
      Stop(true);
      return result;
    }
    return Await(marker);
  }

 private:
  bool Start(std::string* error) {
    int in_fds[2], err_fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in_fds) != 0) {
      *error = std::string("socketpair: ") + std::strerror(errno);
      return false;
    }
    if (::pipe2(err_fds, O_CLOEXEC) != 0) {
      *error = std::string("pipe: ") + std::strerror(errno);
      ::close(in_fds[0]);
      ::close(in_fds[1]);
      return false;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in_fds[1], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err_fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    std::string argv0 = program_;
    char* argv[] = {argv0.data(), nullptr};
    pid_t pid = -1;
    const int spawn_rc = ::posix_spawn(&pid, program_.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in_fds[1]);
    ::close(err_fds[1]);
    if (spawn_rc != 0) {
      ::close(in_fds[0]);
      ::close(err_fds[0]);
      *error = "cannot start " + program_ + ": " + std::strerror(spawn_rc);
      return false;
    }
    pid_ = pid;
    in_fd_ = in_fds[0];
    err_fd_ = err_fds[0];
    SetNonBlocking(err_fd_);
    return true;
  }

  bool Send(const std::string& text) {
    std::size_t sent = 0;
    while (sent < text.size()) {
      const ssize_t n = ::send(in_fd_, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  // Reads gnuplot's stderr until the marker line (ok unless GPVAL_ERRNO was set), its exit, or the
  // timeout; a session that died or hung is stopped and the next plot starts a new one.
  ProcessResult Await(const std::string& marker) {
    ProcessResult result;
    std::string errors;
    const auto deadline = std::chrono::steady_clock::now() + kGnuplotTimeout;
    for (;;) {
      const std::size_t at = errors.find(marker);
      if (at != std::string::npos && errors.find('\n', at) != std::string::npos) {
        const int errno_value = std::atoi(errors.c_str() + at + marker.size());
        std::string messages = errors.substr(0, at);
        Trim(&messages);
        result.ok = errno_value == 0;
        if (!result.ok) result.error = messages.empty() ? "gnuplot reported error " + std::to_string(errno_value) : messages;
        return result;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        Stop(true);
        result.error = "gnuplot timed out after " + std::to_string(kGnuplotTimeout.count()) + " s";
        return result;
      }
      pollfd fds[1] = {{err_fd_, POLLIN, 0}};
      const int n = ::poll(fds, 1, static_cast<int>(left.count()));
      if (n < 0 && errno != EINTR) break;
      if (n <= 0) continue;
      char buffer[4096];
      const ssize_t got = ::read(err_fd_, buffer, sizeof buffer);
      if (got > 0) {
        errors.append(buffer, static_cast<std::size_t>(got));
        // Keep the tail: the marker comes last, and the first messages say most.
        if (errors.size() > 4 * kMaxStderr) errors.erase(kMaxStderr, errors.size() - 2 * kMaxStderr);
      }
      if (got == 0 || (got < 0 && errno != EAGAIN && errno != EINTR)) break;
    }
    // gnuplot exited before the marker.
    const int status = Stop(false);
    if (errors.size() > kMaxStderr) errors.resize(kMaxStderr);
    Trim(&errors);
    result.error = errors.empty() ? "gnuplot exited with status " + std::to_string(status) : errors;
    return result;
  }

  std::string Drain() {
    std::string errors;
    char buffer[4096];
    ssize_t got;
    while ((got = ::read(err_fd_, buffer, sizeof buffer)) > 0 && errors.size() < kMaxStderr)
      errors.append(buffer, static_cast<std::size_t>(got));
    Trim(&errors);
    return errors;
  }

  static void Trim(std::string* text) {
    while (!text->empty() && std::isspace(static_cast<unsigned char>(text->back()))) text->pop_back();
    std::size_t first = 0;
    while (first < text->size() && std::isspace(static_cast<unsigned char>((*text)[first]))) ++first;
    text->erase(0, first);
  }

  // Ends the session (EOF on its stdin lets gnuplot exit; `kill` for a hung one); the wait status.
  int Stop(bool kill) {
    if (pid_ < 0) return 0;
    ::close(in_fd_);
    ::close(err_fd_);
    if (kill) ::kill(pid_, SIGKILL);
    int status = 0;
    pid_t waited;
    do {
      waited = ::waitpid(pid_, &status, 0);
    } while (waited < 0 && errno == EINTR);
    pid_ = in_fd_ = err_fd_ = -1;
    return status;
  }

  std::string program_;
  pid_t pid_ = -1;
  int in_fd_ = -1, err_fd_ = -1;
  unsigned long runs_ = 0;
};

// The process-wide session, restarted when PNEUSHIELD_GNUPLOT names another program; plots from
// several threads take turns.
ProcessResult RunGnuplot(const std::string& program, const std::string& script) {
  static std::mutex mutex;
  static std::unique_ptr<GnuplotSession> session;
  std::lock_guard<std::mutex> lock(mutex);
  if (!session || session->program() != program) session = std::make_unique<GnuplotSession>(program);
  return session->Run(script);
}

// ---- script generation ------------------------------------------------------------------------

std::string Number(double v) { return std::isfinite(v) ? FormatNumber(v) : "NaN"; }

class Script {
 public:
  // `reset session`: the gnuplot session outlives one plot, and each plot starts from the defaults.
  Script(int width, int height, const fs::path& output) {
    out_ << "reset session\n"
         << "set terminal svg size " << width << "," << height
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

  // Per-plot settings, all set explicitly so that multiplot panels do not inherit each other's. With
  // `ranges`, the axes span exactly them (the legend placement computed where the points land).
  void Axes(const std::string& title, const std::string& x_label, const std::string& y_label, bool log_x,
            bool log_y, const AxisRanges* ranges = nullptr) {
    out_ << "set title " << Text(title) << "\n"
         << "set xlabel " << Text(x_label) << "\n"
         << "set ylabel " << Text(y_label) << "\n"
         << "unset logscale\n"
         << "unset arrow\n"
         << "unset label\n"
         << "set offsets 0, 0, 0, 0\n";
    // '%g': a log axis's tics read 0.001, 0.01, ... rather than padded to a common number of decimals.
    out_ << (log_x ? "set logscale x 10\nset format x '%g'\n" : "set format x '% h'\n");
    out_ << (log_y ? "set logscale y 10\nset format y '%g'\n" : "set format y '% h'\n");
    if (ranges) {
      out_ << "set xrange [" << Number(ranges->x_min) << ":" << Number(ranges->x_max) << "]\n"
           << "set yrange [" << Number(ranges->y_min) << ":" << Number(ranges->y_max) << "]\n";
    } else {
      // Log axes would otherwise round out to whole decades, wasting most of the frame.
      out_ << (log_x ? "set autoscale xfix\n" : "set autoscale x\n");
      out_ << (log_y ? "set autoscale yfix\n" : "set autoscale y\n");
    }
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

// Line and point style of style index i: the palette's colours first, then the same colours dashed
// and with other point shapes, so that kPaletteSize * kDashCount curves all look different.
constexpr int kDashCount = 5;                               // gnuplot dash types 1 (solid) to 5
const int kPointTypes[kDashCount] = {7, 5, 9, 13, 11};     // filled circle, square, triangles, diamond
std::string SeriesStyle(int index, bool lines, bool points) {
  const int level = (index / kPaletteSize) % kDashCount;
  std::ostringstream out;
  out << " lc rgb '" << kPalette[index % kPaletteSize] << "'";
  if (lines) out << " lw 1.5" << (level ? " dt " + std::to_string(level + 1) : std::string());
  if (points) out << " pt " << kPointTypes[level] << " ps 0.7";
  return out.str();
}

// A reference line's label goes below the line near the top of the frame (above it it would leave the
// frame); a point's label to the left of the point in the right quarter (to its right it would).
bool ReferenceLabelBelow(const AxisRanges& r, const ReferenceLine& line) { return GraphY(r, line.y) > 0.85; }
bool LabelLeftOfPoint(const AxisRanges& r, const PlotLabel& label) { return GraphX(r, label.x) > 0.75; }

// The key command for a placement; the sample length and spacing are fixed because the placement
// estimated the key's size with them.
std::string KeyCommand(const LegendPlacement& placement) {
  std::string where;
  switch (placement.where) {
    case LegendWhere::kNone:
    case LegendWhere::kTopRight: where = "inside top right"; break;
    case LegendWhere::kTopLeft: where = "inside top left"; break;
    case LegendWhere::kBottomLeft: where = "inside bottom left"; break;
    case LegendWhere::kBottomRight: where = "inside bottom right"; break;
    case LegendWhere::kOutsideRight: where = "outside right top vertical"; break;
    case LegendWhere::kBelow: where = "outside center bottom horizontal maxrows 4"; break;
  }
  return "set key " + where + " samplen 3 spacing 1 noenhanced";
}

// Appends the data and plot command of one spec. False when it has nothing to draw.
// right_margin_chars: the right margin (a key outside right needs its width), -1 for gnuplot's own.
bool AppendPlot(Script* script, const PlotSpec& spec, const PlotGeometry& geometry, int right_margin_chars = -1) {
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
  const AxisRanges ranges = AxisRangesOf(spec);
  // Without a drawable point gnuplot's autoscaling reports the plot as empty (a log axis with no positive
  // value), which a made-up range would hide.
  bool drawable = false;
  for (const auto& s : spec.series)
    for (std::size_t i = 0; i < s.x.size() && !drawable; ++i)
      drawable = std::isfinite(GraphX(ranges, s.x[i])) && std::isfinite(GraphY(ranges, s.y[i]));
  script->Axes(spec.title, spec.x_label, spec.y_label, spec.log_x, spec.log_y, drawable ? &ranges : nullptr);
  script->raw() << KeyCommand(ChooseLegendPlacement(spec, ranges, geometry)) << "\n"
                << "set rmargin " << right_margin_chars << "\n";

  std::ostream& out = script->raw();
  for (const ReferenceLine& line : spec.reference_lines) {
    out << "set arrow from graph 0, first " << Number(line.y) << " to graph 1, first " << Number(line.y)
        << " nohead lc rgb '#808080' lw 1 dt 2 back\n";
    if (!line.label.empty())
      out << "set label " << Text(line.label) << " at graph 0.995, first " << Number(line.y) << " right offset 0, "
          << (ReferenceLabelBelow(ranges, line) ? "-0.6" : "0.55") << " font ',10' tc rgb '#505050' back\n";
  }
  for (const PlotLabel& label : spec.labels)
    out << "set label " << Text(label.text) << " at first " << Number(label.x) << ", first " << Number(label.y)
        << (LabelLeftOfPoint(ranges, label) ? " right offset -0.5, 0" : " left offset 0.5, 0")
        << " font ',9' tc rgb '#303030' front\n";
  if (spec.x_tick_labels.empty()) {
    out << "set xtics autofreq norotate\n";
  } else {
    out << "set xtics (";
    for (std::size_t i = 0; i < spec.x_tick_labels.size(); ++i)
      out << (i ? ", " : "") << Quote(spec.x_tick_labels[i].second) << " " << Number(spec.x_tick_labels[i].first);
    out << ") rotate by -45 left noenhanced\n";
  }
  int bar_series = 0;
  for (const auto& e : elements) bar_series += e.series->style == PlotSeries::Style::kBars;
  const double bar_width = bar_series ? 0.8 / bar_series : 0.0;
  int bar_rank = 0;
  out << "plot ";
  int next_style = 0;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const PlotSeries& s = *elements[i].series;
    const bool bars = s.style == PlotSeries::Style::kBars;
    const bool points = s.style != PlotSeries::Style::kLines && !bars;
    const bool lines = s.style != PlotSeries::Style::kPoints && !bars;
    out << (i ? ", \\\n     " : "") << elements[i].block;
    if (bars) {
      const double offset = (bar_rank++ - 0.5 * (bar_series - 1)) * bar_width;
      out << " using ($1 + " << Number(offset) << "):2:(" << Number(bar_width) << ") with boxes fs solid 0.75 noborder";
    } else {
      out << " using 1:2 with ";
    }
    switch (s.style) {
      case PlotSeries::Style::kLines: out << "lines"; break;
      case PlotSeries::Style::kPoints: out << "points"; break;
      case PlotSeries::Style::kLinesPoints: out << "linespoints"; break;
      case PlotSeries::Style::kBars: break;
    }
    if (s.faint) {
      out << " lc rgb '#C8C8C8' lw 0.5" << (points ? " pt 7 ps 0.3" : "") << " notitle";
      continue;
    }
    out << SeriesStyle(s.style_index >= 0 ? s.style_index : next_style++, lines, points);
    out << (s.title.empty() ? " notitle" : " title " + Text(s.title));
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
  const ProcessResult run = RunGnuplot(*gnuplot, script);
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

// Absolute: the gnuplot session keeps the working directory it was started in.
fs::path TempPath(const fs::path& svg_path) {
  const fs::path dir = fs::absolute(svg_path.has_parent_path() ? svg_path.parent_path() : fs::path("."));
  return dir / ("." + PlotName(svg_path) + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(g_temp_counter.fetch_add(1)));
}

std::string NoData(const fs::path& svg_path) { return "plot " + PlotName(svg_path) + ": no data, skipped"; }

}  // namespace

// ---- axis ranges and the legend placement -------------------------------------------------------

namespace {

// Widens [lo, hi] by `fraction` of its span each side; a degenerate span by +-10 % (+-1 around 0).
std::pair<double, double> LinearRange(double lo, double hi, double fraction) {
  if (!(hi > lo)) {
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    return {lo - half, lo + half};
  }
  const double pad = fraction * (hi - lo);
  return {lo - pad, hi + pad};
}

// Tight on a log axis; a single decade-less value becomes a factor of 10 around it.
std::pair<double, double> LogRange(double lo, double hi) {
  if (!(hi > lo)) return {lo / std::sqrt(10.0), lo * std::sqrt(10.0)};
  return {lo, hi};
}

struct Extent {
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  void Add(double v, bool log) {
    if (!std::isfinite(v) || (log && v <= 0.0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
};

// Characters of a UTF-8 text (continuation bytes do not count): what its drawn width scales with.
std::size_t Glyphs(const std::string& text) {
  std::size_t n = 0;
  for (unsigned char c : text) n += (c & 0xC0) != 0x80;
  return n;
}

// Axis-aligned box in graph coordinates.
struct Box {
  double x0, x1, y0, y1;
  bool Contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
  bool Overlaps(const Box& o) const { return o.x0 <= x1 && o.x1 >= x0 && o.y0 <= y1 && o.y1 >= y0; }
};

// Whether the segment (ax, ay)-(bx, by) meets the box (Liang-Barsky clipping).
bool SegmentMeets(const Box& box, double ax, double ay, double bx, double by) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = bx - ax, dy = by - ay;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {ax - box.x0, box.x1 - ax, ay - box.y0, box.y1 - ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

// The drawing's estimated layout, in pixels: character size and the plot area inside the margins.
struct Layout {
  double char_w, line_h, area_w, area_h;
};

Layout LayoutOf(const PlotSpec& spec, const PlotGeometry& g) {
  Layout l;
  // Helvetica's mean advance is about 0.55 em; 0.6 over-estimates so that the box is never too small.
  l.char_w = 0.6 * g.font_px;
  l.line_h = 1.3 * g.font_px;
  std::size_t longest_tick = 0;
  for (const auto& tick : spec.x_tick_labels) longest_tick = std::max(longest_tick, Glyphs(tick.second));
  // Left: y tic labels and the y label; bottom: x tics and label (rotated category names need more).
  const double left = 11.0 * l.char_w, right = 3.0 * l.char_w;
  const double top = (spec.title.empty() ? 1.0 : 2.5) * l.line_h;
  const double bottom = 3.5 * l.line_h + 0.75 * static_cast<double>(longest_tick) * l.char_w;
  l.area_w = std::max(g.width_px - left - right, 0.2 * g.width_px);
  l.area_h = std::max(g.height_px - top - bottom, 0.2 * g.height_px);
  return l;
}

// Whether anything drawn from the spec meets the box (graph coordinates, already padded by the marker size).
bool DataMeets(const PlotSpec& spec, const AxisRanges& r, const Layout& layout, const Box& box) {
  int bar_series = 0;
  for (const auto& s : spec.series) bar_series += s.style == PlotSeries::Style::kBars && !s.x.empty();
  const double bar_width = bar_series ? 0.8 / bar_series : 0.0;
  int bar_rank = 0;
  for (const auto& s : spec.series) {
    if (s.x.empty()) continue;
    if (s.style == PlotSeries::Style::kBars) {
      const double offset = (bar_rank++ - 0.5 * (bar_series - 1)) * bar_width;
      const double base = r.log_y ? 0.0 : std::clamp(GraphY(r, 0.0), 0.0, 1.0);
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double gx0 = GraphX(r, s.x[i] + offset - 0.5 * bar_width), gx1 = GraphX(r, s.x[i] + offset + 0.5 * bar_width);
        const double gy = GraphY(r, s.y[i]);
        if (!std::isfinite(gx0) || !std::isfinite(gx1) || !std::isfinite(gy)) continue;
        if (box.Overlaps({std::min(gx0, gx1), std::max(gx0, gx1), std::min(base, gy), std::max(base, gy)})) return true;
      }
      continue;
    }
    const bool lines = s.style != PlotSeries::Style::kPoints;
    double px = NAN, py = NAN;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double gx = GraphX(r, s.x[i]), gy = GraphY(r, s.y[i]);
      if (!std::isfinite(gx) || !std::isfinite(gy)) {
        px = py = NAN;  // a gap: gnuplot does not join across it
        continue;
      }
      if (box.Contains(gx, gy)) return true;
      if (lines && std::isfinite(px) && SegmentMeets(box, px, py, gx, gy)) return true;
      px = gx;
      py = gy;
    }
  }
  const double text_h = layout.line_h / layout.area_h;
  for (const ReferenceLine& line : spec.reference_lines) {
    const double gy = GraphY(r, line.y);
    if (!std::isfinite(gy)) continue;
    if (SegmentMeets(box, 0.0, gy, 1.0, gy)) return true;
    const double w = (static_cast<double>(Glyphs(line.label)) + 1.0) * layout.char_w / layout.area_w;
    const Box text = ReferenceLabelBelow(r, line) ? Box{0.995 - w, 0.995, gy - 1.2 * text_h, gy}
                                                   : Box{0.995 - w, 0.995, gy, gy + 1.2 * text_h};
    if (!line.label.empty() && box.Overlaps(text)) return true;
  }
  for (const PlotLabel& label : spec.labels) {
    const double gx = GraphX(r, label.x), gy = GraphY(r, label.y);
    if (!std::isfinite(gx) || !std::isfinite(gy)) continue;
    const double w = (static_cast<double>(Glyphs(label.text)) + 1.0) * layout.char_w / layout.area_w;
    const Box text = LabelLeftOfPoint(r, label) ? Box{gx - w, gx, gy - 0.5 * text_h, gy + 0.5 * text_h}
                                                : Box{gx, gx + w, gy - 0.5 * text_h, gy + 0.5 * text_h};
    if (box.Overlaps(text)) return true;
  }
  return false;
}

}  // namespace

AxisRanges AxisRangesOf(const PlotSpec& spec) {
  AxisRanges r;
  r.log_x = spec.log_x;
  r.log_y = spec.log_y;
  Extent x, y;
  bool bars = false;
  for (const auto& s : spec.series) {
    const bool is_bar = s.style == PlotSeries::Style::kBars;
    bars = bars || (is_bar && !s.x.empty());
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      // A point counts when it can be drawn: both coordinates finite (and positive on a log axis).
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (spec.log_x && s.x[i] <= 0) || (spec.log_y && s.y[i] <= 0))
        continue;
      x.Add(is_bar ? s.x[i] - 0.5 : s.x[i], spec.log_x);
      x.Add(is_bar ? s.x[i] + 0.5 : s.x[i], spec.log_x);
      y.Add(s.y[i], spec.log_y);
    }
  }
  for (const auto& line : spec.reference_lines) y.Add(line.y, spec.log_y);
  for (const auto& label : spec.labels) {
    x.Add(label.x, spec.log_x);
    y.Add(label.y, spec.log_y);
  }
  if (bars && !spec.log_y) y.Add(0.0, false);
  if (x.empty()) x.lo = x.hi = spec.log_x ? 1.0 : 0.0;
  if (y.empty()) y.lo = y.hi = spec.log_y ? 1.0 : 0.0;
  auto [x_lo, x_hi] = spec.log_x ? LogRange(x.lo, x.hi) : LinearRange(x.lo, x.hi, bars ? 0.0 : 0.04);
  auto [y_lo, y_hi] = spec.log_y ? LogRange(y.lo, y.hi) : LinearRange(y.lo, y.hi, 0.04);
  // Bars stand on the axis: no margin below 0 when every bar is positive.
  if (bars && !spec.log_y && y.lo >= 0.0) y_lo = 0.0;
  if (spec.x_range) std::tie(x_lo, x_hi) = *spec.x_range;
  if (spec.y_range) std::tie(y_lo, y_hi) = *spec.y_range;
  r.x_min = x_lo;
  r.x_max = x_hi;
  r.y_min = y_lo;
  r.y_max = y_hi;
  return r;
}

double GraphX(const AxisRanges& r, double x) {
  if (r.log_x) return x > 0.0 ? std::log10(x / r.x_min) / std::log10(r.x_max / r.x_min) : NAN;
  return (x - r.x_min) / (r.x_max - r.x_min);
}

double GraphY(const AxisRanges& r, double y) {
  if (r.log_y) return y > 0.0 ? std::log10(y / r.y_min) / std::log10(r.y_max / r.y_min) : NAN;
  return (y - r.y_min) / (r.y_max - r.y_min);
}

LegendPlacement ChooseLegendPlacement(const PlotSpec& spec, const AxisRanges& ranges, const PlotGeometry& geometry) {
  LegendPlacement placement;
  std::size_t longest = 0;
  for (const auto& s : spec.series)
    if (!s.faint && !s.title.empty() && !s.x.empty()) {
      ++placement.entries;
      longest = std::max(longest, Glyphs(s.title));
    }
  if (placement.entries == 0) return placement;
  const Layout layout = LayoutOf(spec, geometry);
  // gnuplot's key: per entry a line of text and a sample 3 characters long, with about a character
  // of space around each and the key's own margin.
  const double key_w_px = (static_cast<double>(longest) + 3.0 + 4.0) * layout.char_w;
  const double key_h_px = (placement.entries + 1.0) * layout.line_h;
  const double w = key_w_px / layout.area_w, h = key_h_px / layout.area_h;
  // Markers reach half their size beyond the point.
  const double pad_x = 0.5 * geometry.font_px / layout.area_w, pad_y = 0.5 * geometry.font_px / layout.area_h;
  if (placement.entries <= kMaxInsideKeyEntries && w < 0.6 && h < 0.8) {
    const std::pair<LegendWhere, Box> corners[] = {
        {LegendWhere::kTopRight, {1.0 - w, 1.0, 1.0 - h, 1.0}},
        {LegendWhere::kTopLeft, {0.0, w, 1.0 - h, 1.0}},
        {LegendWhere::kBottomLeft, {0.0, w, 0.0, h}},
        {LegendWhere::kBottomRight, {1.0 - w, 1.0, 0.0, h}},
    };
    for (const auto& [where, box] : corners) {
      const Box padded{box.x0 - pad_x, box.x1 + pad_x, box.y0 - pad_y, box.y1 + pad_y};
      if (!DataMeets(spec, ranges, layout, padded)) {
        placement.where = where;
        placement.x0 = box.x0;
        placement.x1 = box.x1;
        placement.y0 = box.y0;
        placement.y1 = box.y1;
        return placement;
      }
    }
  }
  // Outside: right of the axes while the key takes at most a third of the width, else below them.
  if (key_w_px <= geometry.width_px / 3.0) {
    placement.where = LegendWhere::kOutsideRight;
    placement.x0 = 1.0 + pad_x;
    placement.x1 = 1.0 + pad_x + w;
    placement.y0 = 1.0 - h;
    placement.y1 = 1.0;
  } else {
    placement.where = LegendWhere::kBelow;
    placement.x0 = 0.0;
    placement.x1 = 1.0;
    placement.y0 = -1.0 - h;
    placement.y1 = -1.0;
  }
  return placement;
}

std::optional<std::string> PlotScript(const PlotSpec& spec, const fs::path& output) {
  Script script(800, 500, output);
  if (!AppendPlot(&script, spec, PlotGeometry{})) return std::nullopt;
  return script.str();
}

std::optional<std::string> HeatmapScript(const HeatmapSpec& spec, const fs::path& output) {
  PNEUSHIELD_CHECK(spec.x.size() == spec.y.size() && spec.x.size() == spec.z.size())
      << "heatmap sizes x " << spec.x.size() << ", y " << spec.y.size() << ", z " << spec.z.size();
  if (spec.x.empty()) return std::nullopt;
  Script script(800, 600, output);
  const std::string block = script.Data({&spec.x, &spec.y, &spec.z});
  script.Axes(spec.title, spec.x_label, spec.y_label, spec.log_x, spec.log_y);
  // Viridis stops: perceptually uniform and readable for colour-vision deficiencies.
  script.raw() << "set palette defined (0 '#440154', 1 '#3B528B', 2 '#21908C', 3 '#5DC963', 4 '#FDE725')\n"
               << "set cblabel " << Text(spec.z_label) << "\n"
               << "set colorbox\n"
               // Tight range plus a small margin so edge points are not clipped by the frame.
               << "set autoscale fix\n"
               << "set offsets graph 0.03, graph 0.03, graph 0.03, graph 0.03\n"
               << "plot " << block << " using 1:2:3 with points pt 5 ps 1.2 lc palette notitle\n";
  return script.str();
}

std::optional<std::string> PanelsScript(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const fs::path& output, int columns) {
  if (panels.empty()) return std::nullopt;
  PNEUSHIELD_CHECK(columns >= 1) << "panel columns " << columns;
  const int count = static_cast<int>(panels.size());
  columns = std::min(columns, count);
  const int rows = (count + columns - 1) / columns;
  const int title_height = title.empty() ? 0 : 40;
  const int width = columns == 1 ? 800 : 560 * columns;
  const int height = 320 * rows + title_height;
  Script script(width, height, output);
  script.raw() << "set multiplot layout " << rows << "," << columns << " rowsfirst title " << Text(title)
               << " font 'Helvetica,14'\n";
  const PlotGeometry geometry{static_cast<double>(width) / columns, 320.0, 12.0};
  // Where a key stands outside right, every panel gets the same right margin, so the frames stay aligned.
  int right_margin = -1;
  for (const auto& panel : panels) {
    const LegendPlacement p = ChooseLegendPlacement(panel, AxisRangesOf(panel), geometry);
    if (p.where != LegendWhere::kOutsideRight) continue;
    std::size_t longest = 0;
    for (const auto& s : panel.series)
      if (!s.faint && !s.title.empty()) longest = std::max(longest, Glyphs(s.title));
    right_margin = std::max(right_margin, static_cast<int>(longest) + 8);
  }
  bool any = false;
  for (const auto& panel : panels) {
    const bool drawn = AppendPlot(&script, panel, geometry, right_margin);
    if (!drawn) script.raw() << "set multiplot next\n";  // keep the slot so panels stay aligned
    any = any || drawn;
  }
  if (!any) return std::nullopt;
  return script.str();
}

std::optional<std::string> RenderPlot(const PlotSpec& spec, const fs::path& svg_path) {
  const fs::path temp = TempPath(svg_path);
  const auto script = PlotScript(spec, temp);
  return script ? Render(svg_path, temp, *script) : NoData(svg_path);
}

std::optional<std::string> RenderHeatmap(const HeatmapSpec& spec, const fs::path& svg_path) {
  const fs::path temp = TempPath(svg_path);
  const auto script = HeatmapScript(spec, temp);
  return script ? Render(svg_path, temp, *script) : NoData(svg_path);
}

std::optional<std::string> RenderPanels(const std::vector<PlotSpec>& panels, const std::string& title,
                                        const fs::path& svg_path, int columns) {
  const fs::path temp = TempPath(svg_path);
  const auto script = PanelsScript(panels, title, temp, columns);
  return script ? Render(svg_path, temp, *script) : NoData(svg_path);
}

}  // namespace pneushield
