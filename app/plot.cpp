#include "app/plot.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "flexframe/core/results.hpp"

namespace flexframe {

namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'' ? std::string("''") : std::string(1, c));
  return q + "'";
}

/// Runs gnuplot on `script`; empty on success, else why not.
std::string run_gnuplot(const std::string& script, const std::string& svg) {
  // Without gnuplot the shell exits at once, and writing the script into its closed pipe would
  // raise SIGPIPE and end the whole program (status 141, a race the sanitizer build lost):
  // ignored here, the write fails quietly and the shell's status says why.
  void (*previous)(int) = std::signal(SIGPIPE, SIG_IGN);
  FILE* gp = popen("gnuplot 2>/dev/null", "w");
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
           svg;
  if (status != 0) return "gnuplot failed for " + svg + " (is gnuplot-nox installed?)";
  return "";
}

bool loggable(double v) {
  return v > 0.0 && std::isfinite(v);
}

}  // namespace

std::string plot(const Figure& fig) {
  std::ifstream in(fig.csv);
  std::string line;
  if (!in || !std::getline(in, line)) return fig.csv + ": cannot read";
  const auto names = split_csv_line(line);
  std::ostringstream script;
  script << "set terminal svg size 900,500 dynamic enhanced font 'sans,11'\n"
         << "set output " << quote(fig.svg) << "\n"
         << "set datafile separator ','\n"
         << "set title " << quote(fig.title) << " noenhanced\n"
         << "set xlabel 'time [s]'\nset ylabel " << quote(fig.ylabel) << "\n"
         << "set grid\nset key outside right\nset format y '%.3g'\n"
         << "plot ";
  for (std::size_t k = 0; k < fig.series.size(); ++k) {
    std::size_t column = 0;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == fig.series[k].column) column = i + 1;
    if (column == 0) return fig.csv + ": no column " + fig.series[k].column;
    script << (k ? ", " : "") << quote(fig.csv) << " using 1:" << column
           << " every ::1 with lines lw 1.5 title " << quote(fig.series[k].title) << " noenhanced";
  }
  script << "\n";
  return run_gnuplot(script.str(), fig.svg);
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
         << "set output " << quote(chart.svg) << "\n"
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
  return run_gnuplot(script.str(), chart.svg);
}

}  // namespace flexframe
