# Core: reference generators (exact DS roll-out, minimum jerk, resampled paths).
pma_add_library(reference SOURCES reference.cpp DEPS pma::plant Eigen3::Eigen)
