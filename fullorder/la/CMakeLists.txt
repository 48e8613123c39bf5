target_sources(aqueous_fullorder PRIVATE
  sparse_solver.cpp
)
# saddle-point solvers (direct bordered LU, Schur-complement PCG)
target_sources(aqueous_fullorder PRIVATE
  saddle_point.cpp
)
# restarted right-preconditioned GMRES (non-symmetric fidelity checks)
target_sources(aqueous_fullorder PRIVATE
  gmres.cpp
)
