# Ground: child processes started and stopped by PID with their output in a log file; CPU pinning; SIGINT/SIGTERM
# turned into calls on a thread; the loop threads' scheduling and deadlines; random ids for names unique on a domain;
# the shipped data found from the running executable.
pma_add_library(process SOURCES child_process.cpp signal_watcher.cpp loop_scheduling.cpp unique_id.cpp
  shipped_data.cpp)
target_compile_definitions(pma_process PRIVATE PMA_DATA_FROM_BINDIR="${PMA_DATA_FROM_BINDIR}")
