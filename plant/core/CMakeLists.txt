# Core: dynamical systems (LinearDs, GmrDs with its EM-fitted GMM), the Euler-mu plant, demonstrations.
pma_add_library(plant SOURCES linear_ds.cpp ds_plant.cpp demonstration.cpp gmm.cpp gmr_ds.cpp DEPS Eigen3::Eigen)
