# Core: the run cores that the participants wire to DDS (the plant's stepping loop, the monitor's run recorder, the
# per-run table, the orchestrator's protocol), each with injected clock and publish calls, tested without DDS.
pma_add_library(runtime
  SOURCES plant_loop.cpp run_table.cpp run_recorder.cpp orchestrator.cpp sample_check.cpp peer_watch.cpp source_id.cpp
    state_intake.cpp
  DEPS pma::plant pma::disturb pma::metrics Eigen3::Eigen)
