# Pure plant core: dynamical systems and the Euler-mu plant. No DDS, no I/O.
pma_add_library(plant
  SOURCES linear_ds.cpp ds_plant.cpp
  DEPS Eigen3::Eigen)
