# Pure reference generators (SPEC section 3).
pma_add_library(reference SOURCES reference.cpp DEPS pma::plant Eigen3::Eigen)
