# linear algebra (fullorder/la); the direct solvers are tested in tests/fem
aqueous_add_test(tests_la test_krylov_solver.cpp test_dense_kernels.cpp)
