pma_add_test(disturb_test
  SOURCES step_window_test.cpp white_noise_test.cpp profile_test.cpp disturbance_schedule_test.cpp
    allocation_counter.cpp
  DEPS pma::disturb)
