# Core: search space, evaluator and history, BFO-style search, multistart, the NLopt backend (any objective); the
# worker pool's scheduler.
pma_add_library(optimizer
  SOURCES search_space.cpp random.cpp evaluator.cpp bfo_search.cpp multistart.cpp algorithm.cpp nlopt_solver.cpp
          optimize.cpp scheduler.cpp
  DEPS NLopt::nlopt_cxx)
