pma_add_test(process_test SOURCES cpu_affinity_test.cpp child_process_test.cpp signal_watcher_test.cpp
  loop_scheduling_test.cpp shipped_data_test.cpp unique_id_test.cpp
  DEPS pma::process)
# The path of the built program, whose shipped data the build tree lays out as an installed tree does.
target_compile_definitions(process_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
