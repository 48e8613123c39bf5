# time integration: SUNDIALS CVODE behind std::function hooks
target_sources(aqueous_fullorder PRIVATE
  bdf_integrator.cpp
  refactorable_lu.cpp
  crank_nicolson_block.cpp
)
target_link_libraries(aqueous_fullorder PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SuiteSparse::all)
