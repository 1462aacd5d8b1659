#include "output/report.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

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

/// Removes a file when the scope ends, however it ends.
class RemovedAtEnd {
 public:
  explicit RemovedAtEnd(std::filesystem::path path) : path_(std::move(path)) {}
  ~RemovedAtEnd() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  RemovedAtEnd(const RemovedAtEnd&) = delete;
  RemovedAtEnd& operator=(const RemovedAtEnd&) = delete;

 private:
  std::filesystem::path path_;
};

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

void run_gnuplot(const std::string& script, const std::filesystem::path& log) {
  // gnuplot is started without a shell, its script on stdin from a file beside the log: no path of the output has to
  // survive a command line (an apostrophe, a space or a '$' in it would not), and nothing writes into a pipe.
  const std::filesystem::path script_file = log.parent_path() / (log.stem().string() + ".gp");
  {
    std::ofstream out(script_file, std::ios::binary);
    out << script;
    if (!out.flush()) throw std::runtime_error("plots: cannot write the gnuplot script " + script_file.string());
  }
  const RemovedAtEnd remove_script(script_file);
  const int in = ::open(script_file.c_str(), O_RDONLY | O_CLOEXEC);
  const int err = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (in < 0 || err < 0) {
    const std::string why = std::strerror(errno);
    if (in >= 0) ::close(in);
    if (err >= 0) ::close(err);
    throw std::runtime_error("plots: cannot open the gnuplot script or its log in " + log.parent_path().string() +
                             ": " + why);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in, STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, err, STDERR_FILENO);
  std::string program = "gnuplot";
  char* argv[] = {program.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(in);
  ::close(err);
  if (rc == ENOENT) throw std::runtime_error("plots: gnuplot is not installed (run scripts/install-deps.sh)");
  if (rc != 0) throw std::runtime_error(std::string("plots: cannot start gnuplot: ") + std::strerror(rc));

  // Bounded: a gnuplot that hangs is killed, so that no run waits for its plots forever.
  const auto deadline = std::chrono::steady_clock::now() + kGnuplotTimeout;
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR)
      throw std::runtime_error(std::string("plots: waiting for gnuplot: ") + std::strerror(errno));
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      throw std::runtime_error(
          "plots: gnuplot did not finish within " +
          std::to_string(std::chrono::duration_cast<std::chrono::seconds>(kGnuplotTimeout).count()) +
          " s and was stopped");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("plots: gnuplot failed: " + read_text(log));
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
