# Participant: the optimizer's worker pool and the `pma worker` participant over DDS; the campaign runner (studies
# concurrently over the pool, every evaluation stored as it comes, resumable).
pma_add_library(optimizer_node SOURCES worker_pool.cpp worker_node.cpp campaign.cpp tuning_messages.cpp
  DEPS pma::optimizer pma::tuning pma::optimizer_output pma::transport pma::process pma::scenario spdlog::spdlog)
