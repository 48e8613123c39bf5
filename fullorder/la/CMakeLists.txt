target_sources(aqueous_fullorder PRIVATE
  sparse_solver.cpp
)
