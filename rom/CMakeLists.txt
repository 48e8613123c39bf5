# Reduced-order models of drug transport: snapshots -> POD -> Galerkin
# reduced operators per affine term -> exact LTI online solve with error estimates.
# Sees the full order only through plain data; transport_adapter.cpp is the one
# place that includes physics/. Spectra is used only in .cpp files.
add_library(aqueous_rom STATIC
  full_order.cpp
  hdf5_arrays.cpp
  snapshot_store.cpp
  pod.cpp
  transport_adapter.cpp
  reduced_operators.cpp
  lti_solver.cpp
  modal_truncation.cpp
  sources.cpp
  error_estimator.cpp
  output_adjoint.cpp
  injection_enrichment.cpp
  bolus_transients.cpp
  route_model.cpp
  rom_file.cpp
  # online: a reduced model queried in the full order's terms
  online/scenario_query.cpp
  # offline: the full order as training sees it, greedy training, verification
  offline/full_order_setup.cpp
  offline/greedy_training.cpp
  offline/verification.cpp
)
target_link_libraries(aqueous_rom PUBLIC aqueous_fullorder)
set_target_properties(aqueous_rom PROPERTIES EXPORT_NAME rom)
# The modal solve multiplies complex numbers per mode and output time; without this GCC
# calls __muldc3 (C99 Annex G inf/NaN recovery) for each product. Its operands are finite.
set_source_files_properties(lti_solver.cpp PROPERTIES COMPILE_OPTIONS "-fcx-limited-range")
