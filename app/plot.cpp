#include "app/plot.hpp"

#include <fcntl.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

/// A gnuplot single-quoted string. Control characters (a line break would end the command and
/// start another: a name in a MAT file may hold any byte) become blanks.
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "''";
    } else {
      q += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
    }
  }
  return q + "'";
}

/// Runs gnuplot on `script`, its drawing (its standard output) going into `file`'s temporary,
/// then moves the drawing onto the target; empty on success, else why not. gnuplot is given no
/// file name to open: the temporary is handed to it as an open descriptor. @throws WriteError
/// when the drawing cannot be put in place.
std::string run_gnuplot(const std::string& script, OutputFile& file) {
  const std::string& out = file.where().path;
  const int fd = file.descriptor();
  // Without gnuplot the shell exits at once, and writing the script into its closed pipe would
  // raise SIGPIPE and end the whole program (status 141, a race the sanitizer build lost):
  // ignored here, the write fails quietly and the shell's status says why.
  void (*previous)(int) = std::signal(SIGPIPE, SIG_IGN);
  const int flags = ::fcntl(fd, F_GETFD);
  ::fcntl(fd, F_SETFD, flags & ~FD_CLOEXEC);  // inherited by gnuplot as its standard output
  FILE* gp = popen(("exec gnuplot 2>/dev/null >&" + std::to_string(fd)).c_str(), "w");
  ::fcntl(fd, F_SETFD, flags);
  if (!gp) {
    std::signal(SIGPIPE, previous);
    return "gnuplot could not be started";
  }
  std::fwrite(script.data(), 1, script.size(), gp);
  const int status = pclose(gp);
  std::signal(SIGPIPE, previous);
  // the shell's 127: no such command
  if (status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 127)
    return "gnuplot is not installed (Debian: apt-get install gnuplot-nox, see "
           "scripts/install-deps.sh); no " +
           printable(out);
  if (status != 0) return "gnuplot failed for " + printable(out) + " (is gnuplot-nox installed?)";
  file.commit();
  return "";
}

bool loggable(double v) {
  return v > 0.0 && std::isfinite(v);
}

}  // namespace

std::string AxisTicks::factor() const {
  if (exponent == 0) return "";
  static const char* const digits[10] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string e;
  for (char c : std::to_string(std::abs(exponent))) e += digits[c - '0'];
  return std::string("×10") + (exponent < 0 ? "⁻" : "") + e;
}

AxisTicks axis_ticks(double lo, double hi) {
  AxisTicks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = hi = 0.0;
  if (lo > hi) std::swap(lo, hi);
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  // plain decimals from 0.01 up to 10⁴; beyond, values scaled by an engineering power of ten
  if (magnitude > 0.0 && (magnitude < 1e-2 || magnitude >= 1e4))
    t.exponent = 3 * static_cast<int>(std::floor(std::log10(magnitude) / 3.0));
  double range = hi - lo;
  if (!(range > 1e-12 * magnitude)) range = magnitude > 0.0 ? magnitude : 1.0;  // a constant
  const double raw = range / 6.0;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  const double mantissa = raw / decade;
  t.step = (mantissa < 1.5 ? 1.0 : mantissa < 3.5 ? 2.0 : mantissa < 7.5 ? 5.0 : 10.0) * decade;
  const double shown = t.step / std::pow(10.0, t.exponent);
  t.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(shown) + 1e-9)));
  return t;
}

namespace {

/// "set ytics …" and "set format y …" for the data range of one axis; `label` gains the factor.
void axis_commands(std::ostringstream& script, char axis, double lo, double hi,
                   const std::string& label) {
  const AxisTicks t = axis_ticks(lo, hi);
  const double scale = std::pow(10.0, t.exponent);
  script << std::setprecision(17) << "set " << axis << "tics " << t.step / scale << "\n"
         << "set format " << axis << " '%." << t.decimals << "f'\n"
         << "set " << axis << "label "
         << quote(label + (t.exponent ? " " + t.factor() : std::string())) << " noenhanced\n";
}

}  // namespace

/// Strong colours that stay apart on white, in turn (gnuplot's sixth default is a pale yellow).
constexpr std::array<const char*, 10> kPalette = {"#1f5fbf", "#d62728", "#2ca02c", "#9467bd",
                                                  "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
                                                  "#555555", "#a0a020"};

std::string line_plot_script(const LinePlot& p) {
  const std::string ext = p.out.size() >= 4 ? p.out.substr(p.out.size() - 4) : std::string();
  const bool png = ext == ".png" || ext == ".PNG";
  if (!png && ext != ".svg" && ext != ".SVG")
    throw ParameterError(p.out + ": a plot is written as .svg or .png");
  double x_lo = HUGE_VAL, x_hi = -HUGE_VAL, y_lo = HUGE_VAL, y_hi = -HUGE_VAL;
  auto take = [&](const std::vector<double>& x, const std::vector<double>& y) {
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
      x_lo = std::min(x_lo, x[i]);
      x_hi = std::max(x_hi, x[i]);
      y_lo = std::min(y_lo, y[i]);
      y_hi = std::max(y_hi, y[i]);
    }
  };
  for (const PlotCurve& c : p.curves) take(c.x, c.y);
  for (const PlotMarks& m : p.marks) take(m.x, m.y);
  std::ostringstream script;
  script << (png ? "set terminal pngcairo size 1200,700 enhanced font 'sans,11'\n"
                 : "set terminal svg size 900,520 dynamic enhanced font 'sans,11'\n")
         << "set title " << quote(p.title) << " noenhanced\n"
         << "set grid\nset key below\n"
         // room at the ends, so that points at the first and last time are not on the border
         << "set autoscale fix\nset offsets graph 0.01, graph 0.02, graph 0.04, graph 0.04\n";
  if (x_lo > x_hi) x_lo = x_hi = y_lo = y_hi = 0.0;  // nothing finite: empty axes
  const AxisTicks xt = axis_ticks(x_lo, x_hi), yt = axis_ticks(y_lo, y_hi);
  axis_commands(script, 'x', x_lo, x_hi, p.xlabel);
  axis_commands(script, 'y', y_lo, y_hi, p.ylabel);
  const double xs = std::pow(10.0, -xt.exponent), ys = std::pow(10.0, -yt.exponent);
  auto block = [&](const std::string& name, const std::vector<double>& x,
                   const std::vector<double>& y) {
    script << name << " << EOD\n";
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
      // every digit: a small change on a large offset (1.0000057 ± 1e-9) must stay drawn
      if (std::isfinite(x[i]) && std::isfinite(y[i]))
        script << exact_text(x[i] * xs) << " " << exact_text(y[i] * ys) << "\n";
      else
        script << "\n";  // a gap in the line
    }
    script << "EOD\n";
  };
  std::vector<std::string> plots;
  // the first result's curves first, the overlays after them, so that they are drawn on top
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t k = 0; k < p.curves.size(); ++k) {
      const PlotCurve& c = p.curves[k];
      if (c.overlay != (pass == 1)) continue;
      const std::string name = "$c" + std::to_string(k);
      block(name, c.x, c.y);
      plots.push_back(name + " using 1:2 with lines lc rgb '" + kPalette[k % kPalette.size()] +
                      "'" + (c.overlay ? " lw 1.6 dt (7,5)" : " lw 3") + " title " +
                      quote(c.title) + " noenhanced");
    }
  for (std::size_t k = 0; k < p.marks.size(); ++k) {
    const PlotMarks& m = p.marks[k];
    const std::string name = "$m" + std::to_string(k);
    block(name, m.x, m.y);
    plots.push_back(name + " using 1:2 with points pt " + std::to_string(m.point) +
                    " ps 1.5 lw 1.5 lc rgb 'black' title " + quote(m.title) + " noenhanced");
  }
  if (plots.empty()) plots.push_back("NaN notitle");
  script << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) script << (k ? ", \\\n  " : "") << plots[k];
  script << "\n";
  return script.str();
}

std::string plot_lines(const LinePlot& p) {
  const std::string script = line_plot_script(p);
  OutputFile file(p.out);
  return run_gnuplot(script, file);
}

std::string plot(const Figure& fig) {
  ResultTable table;
  try {
    table = read_results(fig.csv);
  } catch (const ParameterError& e) {
    return e.what();
  }
  LinePlot p;
  p.out = fig.svg;
  p.title = fig.title;
  p.ylabel = fig.ylabel;
  for (const PlotSeries& s : fig.series) {
    const int k = table.find(s.column);
    if (k < 0) return fig.csv + ": no column " + s.column;
    p.curves.push_back({s.title, table.columns[0], table.columns[k], false});
  }
  p.marks = fig.marks;
  return plot_lines(p);
}

std::string plot_loglog(const LogLogChart& chart) {
  // the data range, for the top edge where the marks go: a decade above the highest point
  double y_lo = HUGE_VAL, y_hi = -HUGE_VAL, x_lo = HUGE_VAL, x_hi = -HUGE_VAL;
  auto take_x = [&](double x) {
    if (!loggable(x)) return;
    x_lo = std::min(x_lo, x);
    x_hi = std::max(x_hi, x);
  };
  for (const ScatterSeries& s : chart.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!loggable(s.x[i]) || !loggable(s.y[i])) continue;
      take_x(s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  for (const EdgeMark& m : chart.marks) take_x(m.x);
  if (!(x_lo <= x_hi)) return "nothing to draw in " + chart.svg;
  if (!(y_lo <= y_hi)) y_lo = y_hi = 1.0;
  const double top = std::pow(10.0, std::ceil(std::log10(y_hi)) + 1.0);
  const double bottom = std::pow(10.0, std::floor(std::log10(y_lo)));
  std::ostringstream script;
  script << std::setprecision(17);
  script << "set terminal svg size 900,700 dynamic enhanced font 'sans,11'\n"
         << "set title " << quote(chart.title) << " noenhanced\n"
         << "set xlabel " << quote(chart.xlabel) << " noenhanced\n"
         << "set ylabel " << quote(chart.ylabel) << " noenhanced\n"
         << "set logscale xy\nset grid\nset key below\nset format x '%.0e'\n"
         << "set format y '%.0e'\n"
         << "set xrange [" << x_lo / 2 << ":" << x_hi * 2 << "]\n"
         << "set yrange [" << bottom << ":" << top * 3 << "]\n";
  // data blocks: x y label per line
  int blocks = 0;
  std::vector<std::string> plots;
  for (const ScatterSeries& s : chart.series) {
    const std::string name = "$s" + std::to_string(blocks++);
    script << name << " << EOD\n";
    int points = 0;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!loggable(s.x[i]) || !loggable(s.y[i])) continue;
      script << s.x[i] << " " << s.y[i] << " \""
             << (i < s.labels.size() ? s.labels[i] : std::string()) << "\"\n";
      ++points;
    }
    script << "EOD\n";
    if (points == 0) continue;
    const std::string t = " title " + quote(s.title) + " noenhanced";
    if (s.dashed) {
      plots.push_back(name + " using 1:2 with lines dt 2 lw 1" + t);
    } else {
      plots.push_back(name + " using 1:2 with " + (s.lines ? "linespoints" : "points") +
                      " lw 1.5 pt " + std::to_string(s.point) + " ps 0.8" +
                      (s.color > 0 ? " lc " + std::to_string(s.color) : std::string()) +
                      (s.dash > 0 ? " dt " + std::to_string(s.dash) : std::string()) + t);
      if (!s.labels.empty())
        plots.push_back(name + " using 1:2:3 with labels offset char 0.6,0.6 left font ',8' " +
                        "noenhanced notitle");
    }
  }
  if (!chart.marks.empty()) {
    // marks within 0.15 decade of a group's first share one label, so that labels do not
    // overprint: "rk4 dt 4e-05, 3e-05" (the leading words the group's first label has are dropped)
    std::vector<EdgeMark> marks;
    for (const EdgeMark& m : chart.marks)
      if (loggable(m.x)) marks.push_back(m);
    std::sort(marks.begin(), marks.end(),
              [](const EdgeMark& a, const EdgeMark& b) { return a.x < b.x; });
    script << "$marks << EOD\n";
    for (std::size_t i = 0; i < marks.size();) {
      std::string label = marks[i].label;
      std::size_t j = i + 1;
      for (; j < marks.size() && marks[j].x < marks[i].x * std::pow(10.0, 0.15); ++j) {
        const std::string& more = marks[j].label;
        std::size_t common = 0;  // the end of the shared leading words
        for (std::size_t c = 0; c < more.size() && c < marks[i].label.size(); ++c) {
          if (more[c] != marks[i].label[c]) break;
          if (more[c] == ' ') common = c + 1;
        }
        label += ", " + more.substr(common);
      }
      script << marks[i].x << " " << top << " \"" << label << "\"\n";
      for (std::size_t k = i + 1; k < j; ++k) script << marks[k].x << " " << top << " \"\"\n";
      i = j;
    }
    script << "EOD\n";
    plots.push_back("$marks using 1:2 with points pt 2 ps 1.6 lw 2 lc rgb 'red' title " +
                    quote(chart.marks_title) + " noenhanced");
    plots.push_back(
        "$marks using 1:2:3 with labels rotate by -90 offset char 0,-1 left font ',8' "
        "tc rgb 'red' noenhanced notitle");
    script << "set arrow from graph 0, first " << top << " to graph 1, first " << top
           << " nohead dt 3 lc rgb 'red'\n";
  }
  script << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) script << (k ? ", \\\n  " : "") << plots[k];
  script << "\n";
  OutputFile file(chart.svg);
  return run_gnuplot(script.str(), file);
}

}  // namespace flexframe
