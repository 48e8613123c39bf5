aqueous_add_test(tests_physics test_heat.cpp)
