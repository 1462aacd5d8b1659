pma_add_test(plant_test
  SOURCES linear_ds_test.cpp ds_plant_test.cpp
  DEPS pma::plant)
