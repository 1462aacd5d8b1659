# Core: search space, evaluator and history, BFO-style search, multistart, the NLopt backend. Any objective.
pma_add_library(optimizer
  SOURCES search_space.cpp random.cpp evaluator.cpp bfo_search.cpp multistart.cpp algorithm.cpp nlopt_solver.cpp
          optimize.cpp
  DEPS NLopt::nlopt_cxx)
