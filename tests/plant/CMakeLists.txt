pma_add_test(plant_test
  SOURCES linear_ds_test.cpp ds_plant_test.cpp gmm_test.cpp gmr_ds_test.cpp
  DEPS pma::plant)

# The test writes its own LASA-layout .mat files with matio, hence the direct MATIO dependency.
