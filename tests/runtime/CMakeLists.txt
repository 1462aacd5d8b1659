# Unit tests of the run cores (runtime/), without DDS.
pma_add_test(runtime_test SOURCES plant_loop_test.cpp run_table_test.cpp DEPS pma::runtime pma::scenario pma::episode)
pma_add_test(run_recorder_test SOURCES run_recorder_test.cpp DEPS pma::runtime pma::metrics)
pma_add_test(orchestrator_test SOURCES orchestrator_test.cpp DEPS pma::runtime)
pma_add_test(peer_watch_test SOURCES peer_watch_test.cpp DEPS pma::runtime)
pma_add_test(state_intake_test SOURCES state_intake_test.cpp DEPS pma::runtime)
pma_add_test(realtime_loop_test SOURCES realtime_loop_test.cpp lock_counter.cpp ../disturb/allocation_counter.cpp
  DEPS pma::runtime)
