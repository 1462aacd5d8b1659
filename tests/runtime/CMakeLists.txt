# Unit tests of the run cores (runtime/), without DDS.
