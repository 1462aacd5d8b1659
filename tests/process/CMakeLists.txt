pma_add_test(process_test SOURCES cpu_affinity_test.cpp child_process_test.cpp signal_watcher_test.cpp
  loop_scheduling_test.cpp unique_id_test.cpp
  DEPS pma::process)
