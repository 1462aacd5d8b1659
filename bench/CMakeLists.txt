# Google Benchmark programs. episode_bench: steps/s of a full closed-loop episode, library path vs a straight loop
# doing the same mathematics (run it with scripts/bench.sh).
add_executable(episode_bench episode_bench.cpp)
target_link_libraries(episode_bench PRIVATE pma::sim pma::controller pma::plant pma::reference pma::disturb
  benchmark::benchmark pma_warnings)
