# Core: the in-process closed loop (one episode of plant, controller, reference and disturbances).
pma_add_library(episode SOURCES episode.cpp DEPS pma::plant pma::controller pma::disturb pma::metrics)
