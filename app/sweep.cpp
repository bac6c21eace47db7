#include "app/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <new>
#include <sstream>
#include <thread>

#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"
#include "models/scene.hpp"

#ifdef FLEXFRAME_HAVE_MPI
#include <mpi.h>
#endif

namespace flexframe::cli {

namespace {

/// Runs a sweep allows: more would be a typing mistake rather than a study.
constexpr long kMaxRuns = 100000;

const ParamSpec& param_of(const ModelSpec& spec, const std::string& name) {
  std::string names;
  for (const ParamSpec& p : spec.params) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw ParameterError(spec.name + " has no parameter '" + name + "'" +
                       (names.empty() ? std::string(" (it has none)") : " (it has " + names + ")"));
}

}  // namespace

std::pair<std::string, std::vector<SweepValue>> parse_sweep_set(const ModelSpec& spec,
                                                                const std::string& set) {
  const std::size_t eq = set.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ParameterError("--set '" + set + "': expected NAME=VALUE, NAME=A:B:N or NAME=V1,V2,...");
  const std::string name = set.substr(0, eq), text = set.substr(eq + 1);
  const ParamSpec& p = param_of(spec, name);
  std::vector<SweepValue> values;
  const std::size_t colon = text.find(':');
  if (colon != std::string::npos) {
    const std::size_t colon2 = text.find(':', colon + 1);
    if (colon2 == std::string::npos || text.find(':', colon2 + 1) != std::string::npos)
      throw ParameterError("--set " + set + ": a range is A:B:N (from A to B in N values)");
    const double a = parse_param_value(p, text.substr(0, colon));
    const double b = parse_param_value(p, text.substr(colon + 1, colon2 - colon - 1));
    const double n = number_option(
        "--set " + set + ": N", text.substr(colon2 + 1), "a whole number from 1 to 100000",
        [](double v) { return v >= 1.0 && v <= 1e5 && v == std::floor(v); });
    const int count = static_cast<int>(n);
    if (count == 1 && a != b)
      throw ParameterError("--set " + set + ": one value cannot span " + exact_text(a) + " to " +
                           exact_text(b) + "; give N >= 2, or the value alone");
    for (int k = 0; k < count; ++k) {
      // both ends exact; between them a + (b − a)·k/(N − 1)
      const double v = k == count - 1 ? b : a + (b - a) * k / std::max(count - 1, 1);
      values.push_back({v, exact_text(v)});
    }
  } else {
    std::size_t at = 0;
    for (;;) {
      const std::size_t comma = text.find(',', at);
      const std::string item = text.substr(at, comma == std::string::npos ? comma : comma - at);
      if (item.empty()) throw ParameterError("--set " + set + ": an empty value in the list");
      values.push_back({parse_param_value(p, item), item});
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
  }
  return {name, values};
}

std::vector<std::vector<std::pair<std::string, SweepValue>>> sweep_grid(
    const ModelSpec& spec, const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, std::vector<SweepValue>>> axes;
  long count = 1;
  for (const std::string& s : sets) {
    auto axis = parse_sweep_set(spec, s);
    for (const auto& other : axes)
      if (other.first == axis.first)
        throw ParameterError("--set " + s + ": " + axis.first +
                             " is already swept; give all its values in one --set");
    count *= static_cast<long>(axis.second.size());
    if (count > kMaxRuns)
      throw ParameterError("sweep: more than " + std::to_string(kMaxRuns) +
                           " combinations; sweep fewer values");
    axes.push_back(std::move(axis));
  }
  std::vector<std::vector<std::pair<std::string, SweepValue>>> grid(1);
  for (const auto& [name, values] : axes) {
    std::vector<std::vector<std::pair<std::string, SweepValue>>> next;
    for (const auto& partial : grid)
      for (const SweepValue& v : values) {
        next.push_back(partial);
        next.back().emplace_back(name, v);
      }
    grid = std::move(next);
  }
  return grid;
}

namespace {

/// What one run gave, as its row of the summary.
struct RunRecord {
  int code = -1;         ///< exit code of the run alone (0 done); -1 not run
  bool written = false;  ///< its result file was opened (and is kept, complete or not)
  std::string status = "not run";
  long steps = 0;
  double wall = 0.0;
  std::vector<double> final_value, max_abs;  ///< per --summary variable (NaN: none)
};

/// CSV field: quoted when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

/// The process's place among the MPI ranks (rank 0 of 1 without MPI).
struct Ranks {
  int rank = 0, size = 1;
  bool mpi = false;
};

/// Whether this process was started by mpirun / mpiexec (OpenMPI, MPICH, PMIx), and how many
/// copies were: the launcher's environment says so before MPI_Init.
int launched_copies() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(var)) return std::max(1, std::atoi(v));
  return std::getenv("PMIX_RANK") ? 2 : 1;  // PMIx without a size: at least not alone
}

Ranks start_ranks() {
  Ranks r;
  if (launched_copies() <= 1) return r;
#ifdef FLEXFRAME_HAVE_MPI
  int argc = 0;
  char** argv = nullptr;
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.size);
  r.mpi = true;
  if (r.size != launched_copies()) {
    MPI_Finalize();
    throw ParameterError("sweep: the launcher started " + std::to_string(launched_copies()) +
                         " copies, but MPI sees " + std::to_string(r.size) +
                         " (an mpiexec of another MPI than the one flexframe was built with?): "
                         "each copy would run every combination");
  }
  return r;
#else
  throw ParameterError(
      "sweep: started by mpirun as " + std::to_string(launched_copies()) +
      " processes, but this flexframe was built without MPI (install libopenmpi-dev and "
      "rebuild): each copy would run every combination");
#endif
}

/// The largest code over the ranks (each rank's own without MPI).
int worst_code(const Ranks& r, int code) {
#ifdef FLEXFRAME_HAVE_MPI
  if (r.mpi) {
    int worst = code;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return worst;
  }
#endif
  (void)r;
  return code;
}

/// The sum of `count` over the ranks.
int total_over_ranks(const Ranks& r, int count) {
#ifdef FLEXFRAME_HAVE_MPI
  if (r.mpi) {
    int total = 0;
    MPI_Allreduce(&count, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    return total;
  }
#endif
  (void)r;
  return count;
}

/// Rank 0 receives every rank's text; the others get back an empty string.
std::string gather_text(const Ranks& r, const std::string& mine) {
#ifdef FLEXFRAME_HAVE_MPI
  if (r.mpi) {
    const int n = static_cast<int>(mine.size());
    std::vector<int> sizes(static_cast<std::size_t>(r.size)), offsets(sizes.size());
    MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (r.rank == 0) {
      int total = 0;
      for (std::size_t k = 0; k < sizes.size(); ++k) {
        offsets[k] = total;
        total += sizes[k];
      }
      all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                MPI_COMM_WORLD);
    return all;
  }
#endif
  (void)r;
  return mine;
}

void stop_ranks(const Ranks& r) {
#ifdef FLEXFRAME_HAVE_MPI
  if (r.mpi) MPI_Finalize();
#endif
  (void)r;
}

std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "?";
  return name;
}

/// One run of the grid: build, assemble, simulate, write `path`; never throws.
RunRecord run_one(const ModelSpec& spec, const std::vector<std::pair<std::string, double>>& sets,
                  const SolverOptions& options, const std::vector<std::string>& vars,
                  const std::vector<std::string>& summary, const std::string& path) {
  RunRecord rec;
  rec.final_value.assign(summary.size(), NAN);
  rec.max_abs.assign(summary.size(), NAN);
  const auto start = std::chrono::steady_clock::now();
  try {
    const auto model = build_model(spec, resolve_params(spec, sets));
    const Dae dae = assemble(*model, spec.name);
    OutputSelection sel = vars.empty() && !spec.outputs.empty()
                              ? select_outputs(dae, spec.outputs, spec.name + "'s outputs pattern")
                              : select_outputs(dae, vars, "--vars");
    std::vector<int> tabled;
    for (const std::string& name : summary) tabled.push_back(dae.find(name));
    const auto out = open_results(dae, path, std::move(sel));
    rec.written = true;
    const SolverStats stats = simulate(dae, options, [&](double t, const double* y, const double*) {
      out->row(t, y);
      for (std::size_t k = 0; k < tabled.size(); ++k) {
        const double v = y[tabled[k]];
        rec.final_value[k] = v;
        rec.max_abs[k] =
            std::isnan(rec.max_abs[k]) ? std::abs(v) : std::max(rec.max_abs[k], std::abs(v));
      }
    });
    out->commit();
    rec.code = 0;
    rec.status = "ok";
    rec.steps = stats.steps;
  } catch (const Interrupted& e) {
    rec.code = 130;
    rec.status = std::string("interrupted: ") + e.what();
  } catch (const SolverError& e) {
    rec.code = 3;
    rec.status = std::string("solver failed: ") + e.what();
  } catch (const WriteError& e) {
    rec.code = 4;
    rec.status = std::string("not written: ") + e.what();
  } catch (const std::filesystem::filesystem_error& e) {
    rec.code = 4;
    rec.status = std::string("not written: ") + e.what();
  } catch (const ParameterError& e) {
    rec.code = 2;
    rec.status = std::string("bad input: ") + e.what();
  } catch (const ModelError& e) {
    rec.code = 2;
    rec.status = std::string("bad model: ") + e.what();
  } catch (const std::bad_alloc&) {
    rec.code = 5;
    rec.status = "out of memory";
  } catch (const std::exception& e) {
    rec.code = 1;
    rec.status = std::string("internal error: ") + e.what();
  }
  rec.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rec;
}

}  // namespace

int sweep(const SweepArgs& a, const volatile std::sig_atomic_t* stop_request) {
  const ModelSpec& spec = find_model_or_scene(a.run.model);
  const auto grid = sweep_grid(spec, a.run.sets);
  SolverOptions options = solver_options(spec, a.run);
  options.stop_request = stop_request;
  const std::string format = a.format.empty() ? "csv" : a.format;
  if (format != "csv" && format != "mat")
    throw ParameterError("--format must be csv or mat, got '" + format + "'");
  if (a.out_dir.empty()) throw ParameterError("sweep: --out DIR is required");
  // every combination's values checked before anything runs or is written
  std::vector<std::vector<std::pair<std::string, double>>> sets(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    for (const auto& [name, v] : grid[k]) sets[k].emplace_back(name, v.value);
    (void)resolve_params(spec, sets[k]);
  }
  // the output names once, on the first combination's model, before any run: a misspelt
  // --summary or --vars is one message, not a failed run per point of the grid
  if (!grid.empty() && (!a.summary.empty() || !a.run.vars.empty())) {
    const auto model = build_model(spec, resolve_params(spec, sets[0]));
    const Dae dae = assemble(*model, spec.name);
    if (!a.run.vars.empty()) (void)select_outputs(dae, a.run.vars, "--vars");
    for (const std::string& name : a.summary) try {
        (void)dae.find(name);
      } catch (const ModelError& e) {
        throw ParameterError(std::string("--summary: ") + e.what());
      }
  }
  const Ranks ranks = start_ranks();
  int jobs = ranks.mpi ? 1 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!a.jobs.empty())
    jobs = static_cast<int>(
        number_option("--jobs", a.jobs, "a whole number from 1 to 1024",
                      [](double v) { return v >= 1.0 && v <= 1024.0 && v == std::floor(v); }));
  std::filesystem::create_directories(a.out_dir);
  if (ranks.rank == 0)
    for (const auto& entry : std::filesystem::directory_iterator(a.out_dir))
      if (entry.path().filename().string().rfind("run_", 0) == 0) {
        std::cerr << "warning: " << a.out_dir
                  << "/ already holds run_* files; those this sweep does not write stay\n";
        break;
      }
  const int width = std::max(3, static_cast<int>(std::to_string(grid.size()).size()));
  auto file_of = [&](std::size_t k) {
    std::ostringstream s;
    s << "run_" << std::setw(width) << std::setfill('0') << k + 1 << "." << format;
    return s.str();
  };

  // this rank's runs: k = rank, rank + size, … ("in turn"); its threads take them one by one
  std::vector<std::size_t> mine;
  for (std::size_t k = static_cast<std::size_t>(ranks.rank); k < grid.size();
       k += static_cast<std::size_t>(ranks.size))
    mine.push_back(k);
  jobs = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(mine.size(), 1)));
  if (ranks.rank == 0)
    std::cout << spec.name << ": " << grid.size() << (grid.size() == 1 ? " run" : " runs")
              << " into " << a.out_dir << "/, " << ranks.size
              << (ranks.size == 1 ? " process" : " processes (MPI)") << " × " << jobs
              << (jobs == 1 ? " thread" : " threads") << std::endl;
  std::vector<RunRecord> records(grid.size());
  std::atomic<std::size_t> next{0};
  std::mutex print;
  const std::string host = host_name();
  auto worker = [&] {
    for (std::size_t i = next++; i < mine.size(); i = next++) {
      if (stop_request && *stop_request) break;  // interrupted: the rest stay "not run"
      const std::size_t k = mine[i];
      records[k] =
          run_one(spec, sets[k], options, a.run.vars, a.summary, a.out_dir + "/" + file_of(k));
      std::lock_guard<std::mutex> lock(print);
      std::string label;
      for (const auto& [name, v] : grid[k])
        label += (label.empty() ? "" : " ") + name + "=" + v.text;
      std::cout << (ranks.mpi ? "[rank " + std::to_string(ranks.rank) + "] " : std::string())
                << "run " << k + 1 << "/" << grid.size() << " (" << label
                << "): " << records[k].status.substr(0, 300);
      if (records[k].code == 0) std::cout << ", " << records[k].steps << " steps";
      std::cout << ", " << std::setprecision(3) << records[k].wall << " s" << std::endl;
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  // this rank's summary rows, "index<TAB>row" per line, gathered on rank 0
  std::string rows;
  for (std::size_t k : mine) {
    const RunRecord& r = records[k];
    std::ostringstream line;
    line << k + 1;
    for (const auto& [name, v] : grid[k]) line << "," << exact_text(v.value);
    // a failed run's status says where it stopped; its steps are not known exactly
    line << "," << csv_field(r.status) << "," << (r.code == 0 ? std::to_string(r.steps) : "") << ","
         << (r.code == 0 ? file_of(k)
             // a writer keeps its file only when it holds a row
             : r.written && std::filesystem::exists(a.out_dir + "/" + incomplete_path(file_of(k)))
                 ? incomplete_path(file_of(k))
                 : std::string());
    for (std::size_t s = 0; s < a.summary.size(); ++s)
      line << "," << exact_text(r.final_value[s]) << "," << exact_text(r.max_abs[s]);
    line << "," << std::setprecision(4) << r.wall << "," << ranks.rank << "," << csv_field(host);
    rows += std::to_string(k) + "\t" + line.str() + "\n";
  }
  int code = 0, failed = 0;
  for (std::size_t k : mine) {
    code = std::max(code, records[k].code);
    failed += records[k].code != 0;
  }
  const std::string all = gather_text(ranks, rows);
  code = worst_code(ranks, code);
  failed = total_over_ranks(ranks, failed);
  if (ranks.rank == 0) {
    std::vector<std::pair<std::size_t, std::string>> lines;
    std::istringstream in(all);
    for (std::string l; std::getline(in, l);) {
      const std::size_t tab = l.find('\t');
      lines.emplace_back(std::stoul(l.substr(0, tab)), l.substr(tab + 1));
    }
    std::sort(lines.begin(), lines.end());
    std::string header = "run";
    if (!grid.empty())
      for (const auto& [name, v] : grid[0]) header += "," + csv_field(name);
    header += ",status,steps,file";
    for (const std::string& s : a.summary)
      header += "," + csv_field(s + " final") + "," + csv_field(s + " max abs");
    header += ",wall time [s],rank,host";
    const std::string summary_path = a.out_dir + "/summary.csv";
    std::string summary = header + "\n";
    for (const auto& [k, l] : lines) summary += l + "\n";
    write_output_file(summary_path, summary);
    // the table on the terminal: the summary's columns, aligned
    std::vector<std::vector<std::string>> table{split_csv_line(header)};
    for (const auto& [k, l] : lines) table.push_back(split_csv_line(l));
    std::vector<std::size_t> w(table[0].size(), 0);
    for (const auto& row : table)
      for (std::size_t c = 0; c < row.size() && c < w.size(); ++c)
        w[c] = std::max(w[c], std::min<std::size_t>(row[c].size(), 40));
    for (const auto& row : table) {
      std::cout << " ";
      for (std::size_t c = 0; c < row.size() && c < w.size(); ++c)
        std::cout << " " << std::left << std::setw(static_cast<int>(w[c])) << row[c].substr(0, 40);
      std::cout << "\n";
    }
    std::cout << "wrote " << summary_path << " and " << lines.size() - failed << " result files\n";
    if (failed > 0)
      std::cerr << "sweep: " << failed << " of " << lines.size() << " runs failed (their status in "
                << summary_path
                << "); a failed run's rows up to the failure are kept in run_N.incomplete."
                << format << "\n";
  }
  stop_ranks(ranks);
  return code;
}

}  // namespace flexframe::cli
