aqueous_add_test(tests_physics test_heat.cpp)
# flow (issue 3): separate executable so the heat tests stay quick
aqueous_add_test(tests_flow
  test_stokes_exact.cpp
  test_stokes_convergence.cpp
  test_stokes_physics.cpp
  test_flow_basis.cpp
)
