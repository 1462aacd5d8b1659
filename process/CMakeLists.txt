# Ground: child processes started and stopped by PID with their output in a log file; CPU pinning; SIGINT/SIGTERM
# turned into calls on a thread; the loop threads' scheduling and deadlines; random ids for names unique on a domain.
pma_add_library(process SOURCES child_process.cpp signal_watcher.cpp loop_scheduling.cpp unique_id.cpp)
