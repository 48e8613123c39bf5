aqueous_add_test(tests_physics test_heat.cpp)
# flow: separate executable so the heat tests stay quick
aqueous_add_test(tests_flow
  test_stokes_exact.cpp
  test_stokes_convergence.cpp
  test_stokes_physics.cpp
  test_flow_basis.cpp
)
# axisymmetry measure and region-wise grad-div (supine ring vortex, pupil flux)
aqueous_add_test(tests_flow_symmetry test_flow_symmetry.cpp)
# transport: diffusion/MMS convergence, mass balance, well-mixed limit, routes
aqueous_add_test(tests_transport
  test_transport_exact.cpp
  test_transport_convergence.cpp
  test_transport_routes.cpp
  test_transport_eye.cpp
  test_transport_metrics.cpp
)
# fidelity checks: heat advection (+ GMRES), fixed-point Navier-Stokes
aqueous_add_test(tests_flow_fidelity test_heat_advection.cpp test_navier_stokes_fixed_point.cpp)
# saccades: quintic kinematics, wall shear stress, rotating-frame transient flow (temporal order,
# the spin-up of a fluid-filled sphere against its exact solution and against the inertial frame,
# a manufactured Stokes-Coriolis solution)
aqueous_add_test(tests_saccade test_saccade.cpp test_rotating_sphere.cpp test_rotating_frames.cpp)
