target_sources(aqueous_fullorder PRIVATE
  quadrature.cpp
  lagrange.cpp
  fe_space.cpp
  cell_values.cpp
  assembly.cpp
  dirichlet.cpp
  point_locator.cpp
  norms.cpp
  richardson.cpp
)
