# Core: integer step windows, disturbance profiles, the precomputed schedule. Standard library only.
pma_add_library(disturb SOURCES step_window.cpp profile.cpp white_noise.cpp disturbance_schedule.cpp)
