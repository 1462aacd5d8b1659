#include "optimizer/output/tuning_report.hpp"

#include "output/report.hpp"

#include <sys/wait.h>

#include <array>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pma::optimizer {

void write_history_csv(std::ostream& out, const std::vector<Parameter>& parameters,
                       const std::vector<EvaluationRecord>& history, std::string_view value_name) {
  out << "id";
  for (const Parameter& p : parameters) out << ',' << p.name;
  out << ',' << value_name << ",failed,best\n";
  for (const EvaluationRecord& r : history) {
    out << r.id;
    for (const double x : r.x) {
      out << ',';
      write_number(out, x);
    }
    out << ',';
    write_number(out, r.f);
    out << ',' << (r.failed ? 1 : 0) << ',';
    write_number(out, r.best);
    out << '\n';
  }
}

std::string convergence_plot_script(const ConvergencePlot& p, std::int64_t failures) {
  // Columns: 1 id, 2..n+1 the parameters, n+2 the value, n+3 failed, n+4 best.
  const std::size_t value = p.parameters + 2;
  const std::size_t failed = value + 1;
  const std::size_t best = value + 2;
  std::ostringstream s;
  s << "set datafile separator ','\nset key top right\nset grid\nset logscale y\nset format y '%.0e'\n";
  s << "set terminal pngcairo size 1000,600 noenhanced font 'sans,10'\n";
  s << "set output " << gnuplot_quoted(p.png) << "\n";
  s << "set title " << gnuplot_quoted(p.title) << "\n";
  s << "set xlabel 'evaluation'\nset ylabel " << gnuplot_quoted(p.value_name) << "\n";
  s << "plot " << gnuplot_quoted(p.csv) << " using 1:(column(" << failed << ") == 0 ? column(" << value
    << ") : 1/0) skip 1 with points pt 7 ps 0.4 lc rgb '#9ecae1' title "
    << gnuplot_quoted("evaluations (" + std::to_string(failures) + " failed, not shown)") << ", "
    << gnuplot_quoted(p.csv) << " using 1:" << best << " skip 1 with steps lw 2 lc rgb '#d62728' title 'best so far'\n";
  return s.str();
}

void render_convergence_plot(const ConvergencePlot& plot, std::int64_t failures) {
  const std::filesystem::path log = plot.png.parent_path() / ".gnuplot-convergence.log";
  run_gnuplot(convergence_plot_script(plot, failures), log);
  std::filesystem::remove(log);
}

}  // namespace pma::optimizer
