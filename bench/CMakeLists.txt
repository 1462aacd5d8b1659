# Google Benchmark programs. episode_bench: steps/s of a full closed-loop episode, library path vs a straight loop
# doing the same mathematics (run it with scripts/bench.sh).
add_executable(episode_bench episode_bench.cpp)
target_link_libraries(episode_bench PRIVATE pma::episode pma::controller pma::plant pma::reference pma::disturb
  benchmark::benchmark pma_warnings)

# dds_pingpong: bare Fast DDS round trips (raw API, not pma::net::DdsNode) with the project's topics, sample types,
# QoS profiles and SHM-only transport: the baseline the lockstep loop is compared with (run it with
# scripts/bench_dds.sh). pma::transport gives it the topic table and the built-in profile text only.
add_executable(dds_pingpong dds_pingpong.cpp)
# pma::transport for the topic table, the shipped QoS profiles and the names of the summary's status.
target_link_libraries(dds_pingpong PRIVATE pma::transport pma::idl fastrtps fastcdr CLI11::CLI11 pma_warnings)

# tuning_bench: evaluations each tuning algorithm needs to come within 1% of a dense grid's best ISE (run it with
# scripts/bench_campaign.sh, which also measures campaign wall time against the number of workers).
add_executable(tuning_bench tuning_bench.cpp)
target_compile_definitions(tuning_bench PRIVATE PMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(tuning_bench PRIVATE pma::tuning pma::optimizer pma::scenario CLI11::CLI11 fmt::fmt
  pma_warnings)
