#include "app/run_files.hpp"

#include <fstream>
#include <memory>
#include <stdexcept>

#include "output/report.hpp"
#include "runtime/run_status.hpp"

namespace pma {

EpisodeResult simulate_scenario(const Scenario& s) {
  DsPlant plant = make_plant(s);
  const std::unique_ptr<Controller> controller = make_controller(s);
  EpisodeOptions options;
  options.divergence_bound = s.plant.divergence_bound;
  return run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, options);
}

void write_run_files(const Scenario& s, const EpisodeResult& r, const std::filesystem::path& dir, bool plots,
                     double wall_ms, const std::string& title) {
  const std::filesystem::path csv = dir / "trajectory.csv";
  {
    std::ofstream out(csv);
    write_trajectory_csv(out, r.trajectory, s.h);
    if (!out.flush()) throw std::runtime_error(csv.string() + ": write failed");
  }
  nlohmann::json summary = {
      {"scenario", s.name},
      {"status", std::string(runtime::to_string(r.diverged ? runtime::RunStatus::diverged : runtime::RunStatus::ok))},
      {"controller", controller_type(s.controller)},
      {"steps", s.steps},
      {"h", s.h},
      {"metrics", metrics_to_json(r.metrics)},
      {"controller_faults", r.controller_faults},
      {"wall_time_ms", wall_ms},
      {"config", scenario_to_json(s)},
  };
  if (r.diverged_at) summary["diverged_at"] = *r.diverged_at;
  {
    std::ofstream out(dir / "summary.json");
    out << summary.dump(2) << '\n';
    if (!out.flush()) throw std::runtime_error((dir / "summary.json").string() + ": write failed");
  }
  if (!plots) return;
  PlotRequest request{csv, dir, title, s.dim(), s.xi0, s.target, {}};
  for (const auto& e : s.schedule->events()) {
    request.shaded_windows.emplace_back(static_cast<double>(e.window.first) * s.h,
                                        static_cast<double>(e.window.last) * s.h);
  }
  render_plots(request);
}

}  // namespace pma
