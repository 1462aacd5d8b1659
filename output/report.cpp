#include "output/report.hpp"

#include <pthread.h>
#include <unistd.h>

#include <csignal>

#include <sys/wait.h>
#include <array>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pma {
void write_number(std::ostream& out, double x) {
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  out.write(buf.data(), end - buf.data());
}

std::string gnuplot_quoted(const std::filesystem::path& p) {
  std::string s = "'";
  for (const char c : p.string()) {
    if (c == '\'')
      s += "''";  // gnuplot single-quote escaping
    else
      s += c;
  }
  return s + "'";
}

namespace {

/// Blocks SIGPIPE in this thread for a scope and discards one raised meanwhile: the script goes into a pipe, and a
/// gnuplot that is missing or dies early would otherwise kill the whole process without a message instead of letting
/// run_gnuplot report it. (SIGPIPE from a write goes to the writing thread.)
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigemptyset(&pending);
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &previous_);
  }
  ~SigpipeBlock() {
    sigset_t pending;
    sigemptyset(&pending);
    sigpending(&pending);
    if (!was_pending_ && sigismember(&pending, SIGPIPE) == 1) {
      const timespec now{};
      sigtimedwait(&pipe_, nullptr, &now);
    }
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;

 private:
  sigset_t pipe_{};
  sigset_t previous_{};
  bool was_pending_ = false;
};

}  // namespace

void run_gnuplot(const std::string& script, const std::filesystem::path& log) {
  const SigpipeBlock no_sigpipe;
  const std::string command = "gnuplot 2> " + gnuplot_quoted(log) + " > /dev/null";
  FILE* pipe = popen(command.c_str(), "w");
  if (pipe == nullptr) throw std::runtime_error("plots: cannot start gnuplot");
  std::fwrite(script.data(), 1, script.size(), pipe);
  const int status = pclose(pipe);
  if (status != 0) {
    std::ifstream in(log);
    std::stringstream err;
    err << in.rdbuf();
    const bool missing = WIFEXITED(status) && WEXITSTATUS(status) == 127;
    throw std::runtime_error(missing ? std::string("plots: gnuplot is not installed (run scripts/install-deps.sh)")
                                     : "plots: gnuplot failed: " + err.str());
  }
}

namespace {

const std::array<const char*, 6> kColors{"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"};

}  // namespace

void write_trajectory_header(std::ostream& out, std::size_t dim) {
  out << "k,t";
  for (const char* name : {"xi_", "ref_", "u_", "d_"}) {
    for (std::size_t i = 0; i < dim; ++i) out << ',' << name << i;
  }
  out << '\n';
}

void write_trajectory_row(std::ostream& out, std::int64_t k, double h, std::span<const double> xi,
                          std::span<const double> reference, std::span<const double> u, std::span<const double> d) {
  out << k << ',';
  write_number(out, static_cast<double>(k) * h);
  for (const std::span<const double> values : {xi, reference, u, d}) {
    for (const double x : values) {
      out << ',';
      write_number(out, x);
    }
  }
  out << '\n';
}

void write_trajectory_csv(std::ostream& out, const Trajectory& tr, double h) {
  const auto d = static_cast<std::size_t>(tr.xi.rows());
  write_trajectory_header(out, d);
  for (Eigen::Index k = 0; k < tr.samples(); ++k) {
    write_trajectory_row(out, k, h, {tr.xi.col(k).data(), d}, {tr.reference.col(k).data(), d}, {tr.u.col(k).data(), d},
                         {tr.d.col(k).data(), d});
  }
}

nlohmann::json metrics_to_json(const Metrics& m) {
  return {{"ise", m.ise},        {"ise_axis", m.ise_axis},       {"iae", m.iae},
          {"itae", m.itae},      {"final_error", m.final_error}, {"max_error", m.max_error},
          {"samples", m.samples}};
}

void render_plots(const PlotRequest& r) {
  const auto d = static_cast<int>(r.dim);
  std::ostringstream s;
  s << "set datafile separator ','\nset key outside right top\nset grid\n";
  s << "set terminal pngcairo size 1000,600 noenhanced font 'sans,10'\n";
  // Column numbers: 1 k, 2 t, then xi_i at 3+i, ref_i at 3+d+i.
  s << "set output " << gnuplot_quoted(r.out_dir / "time.png") << "\n";
  s << "set title " << gnuplot_quoted(r.title + ": xi and xi* against time")
    << "\nset xlabel 't [s]'\nset ylabel 'xi'\n";
  for (const auto& [t0, t1] : r.shaded_windows) {
    s << "set object rect from " << t0 << ", graph 0 to " << t1
      << ", graph 1 fc rgb '#f4cccc' fs solid 0.6 noborder behind\n";
  }
  s << "plot ";
  for (int i = 0; i < d; ++i) {
    const char* color = kColors[static_cast<std::size_t>(i) % kColors.size()];
    s << (i ? ", " : "") << gnuplot_quoted(r.csv) << " using 2:" << 3 + i << " skip 1 with lines lw 2 lc rgb '" << color
      << "' title 'xi_" << i << "', " << gnuplot_quoted(r.csv) << " using 2:" << 3 + d + i
      << " skip 1 with lines lw 1.5 dt 2 lc rgb '" << color << "' title 'xi*_" << i << "'";
  }
  s << "\nunset object\n";
  if (d >= 2) {
    s << "set output " << gnuplot_quoted(r.out_dir / "phase.png") << "\n";
    s << "set title " << gnuplot_quoted(r.title + ": phase plane") << "\nset xlabel 'xi_0'\nset ylabel 'xi_1'\n";
    s << "set size ratio -1\n";
    s << "$marks << EOD\n" << r.xi0[0] << ',' << r.xi0[1] << "\n\n\n" << r.target[0] << ',' << r.target[1] << "\nEOD\n";
    s << "plot " << gnuplot_quoted(r.csv) << " using 3:4 skip 1 with lines lw 2 lc rgb '#1f77b4' title 'xi', "
      << gnuplot_quoted(r.csv) << " using " << 3 + d << ':' << 4 + d
      << " skip 1 with lines lw 1.5 dt 2 lc rgb '#d62728' title 'xi*', "
      << "$marks index 0 using 1:2 with points pt 7 ps 1.5 lc rgb 'black' title 'xi_0', "
      << "$marks index 1 using 1:2 with points pt 3 ps 2 lw 2 lc rgb '#2ca02c' title 'xi_f'\n";
  }
  run_gnuplot(s.str(), r.out_dir / ".gnuplot.log");
  std::filesystem::remove(r.out_dir / ".gnuplot.log");
}

StagedOutput::StagedOutput(std::filesystem::path destination) : destination_(std::move(destination)) {
  const std::filesystem::path parent = destination_.parent_path().empty() ? "." : destination_.parent_path();
  std::filesystem::create_directories(parent);
  staging_ = parent / ("." + destination_.filename().string() + ".staging-" + std::to_string(::getpid()));
  std::filesystem::remove_all(staging_);
  std::filesystem::create_directories(staging_);
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  std::filesystem::remove_all(staging_, ec);
}

void StagedOutput::commit() {
  std::filesystem::create_directories(destination_);
  for (const auto& entry : std::filesystem::directory_iterator(staging_)) {
    std::filesystem::rename(entry.path(), destination_ / entry.path().filename());
  }
}

}  // namespace pma
