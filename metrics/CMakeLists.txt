# Core: the performance index (ISE, IAE, ITAE, final and max error), loop statistics, the run record (Trajectory).
pma_add_library(metrics SOURCES metrics.cpp loop_statistics.cpp DEPS Eigen3::Eigen)
