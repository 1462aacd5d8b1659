# Pure disturbance core (SPEC section 5): step windows, profiles, the precomputed schedule. No DDS, no I/O,
# standard library only.
pma_add_library(disturb
  SOURCES step_window.cpp profile.cpp white_noise.cpp disturbance_schedule.cpp)

# The disturbance injector participant (DDS client).
pma_add_library(injector SOURCES injector.cpp DEPS pma::dds pma::scenario spdlog::spdlog)
