# time integration (fullorder/time)
aqueous_add_test(tests_time test_crank_nicolson_block.cpp)
