# Ground: child processes started and stopped by PID with their output in a log file; CPU pinning.
pma_add_library(process SOURCES child_process.cpp)
