# Unit tests of the run cores (runtime/), without DDS.
# The lockstep cross-check builds its parts from the shipped scenarios and runs their in-process twin: the test alone
# links pma::scenario and pma::episode.
pma_add_test(runtime_test SOURCES plant_loop_test.cpp run_table_test.cpp DEPS pma::runtime pma::scenario pma::episode)
