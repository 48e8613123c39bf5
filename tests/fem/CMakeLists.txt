# tests for fullorder/fem (and fullorder/la, mesh/box_mesh: same work package)
aqueous_add_test(tests_fem
  test_quadrature.cpp
  test_lagrange.cpp
  test_box_mesh.cpp
  test_fe_space.cpp
  test_exactness.cpp
  test_assembly.cpp
  test_convergence.cpp
  test_point_locator.cpp
  test_norms.cpp
  test_sparse_solver.cpp
)
# observed order / Richardson extrapolation (mesh-independence study)
aqueous_add_test(tests_richardson test_richardson.cpp)
