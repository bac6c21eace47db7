#include "app/plot.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/csv_writer.hpp"

namespace flexframe {

namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'' ? std::string("''") : std::string(1, c));
  return q + "'";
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
  FILE* gp = popen("gnuplot 2>/dev/null", "w");
  if (!gp) return "gnuplot could not be started";
  const std::string s = script.str();
  std::fwrite(s.data(), 1, s.size(), gp);
  const int status = pclose(gp);
  if (status != 0) return "gnuplot failed for " + fig.svg + " (is gnuplot-nox installed?)";
  return "";
}

}  // namespace flexframe
