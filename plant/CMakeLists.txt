# Pure plant core: dynamical systems, the Euler-mu plant, demonstrations and the GMM/GMR model. No DDS, no I/O.
pma_add_library(plant
  SOURCES linear_ds.cpp ds_plant.cpp demonstration.cpp gmm.cpp gmr_ds.cpp
  DEPS Eigen3::Eigen)

# Demonstration files (CSV, LASA .mat): the plant's only I/O, kept out of the pure core.
pma_add_library(plant_io
  SOURCES demonstration_io.cpp
  DEPS pma::plant)
target_link_libraries(pma_plant_io PRIVATE PkgConfig::MATIO)

# The plant participant (DDS node).
pma_add_library(plant_node SOURCES plant_node.cpp DEPS pma::dds pma::scenario pma::metrics spdlog::spdlog)
