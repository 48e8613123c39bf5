target_sources(aqueous_fullorder PRIVATE
  heat.cpp
)
# flow (issue 3): Taylor-Hood Stokes-Brinkman-Boussinesq, flux utilities, affine basis
target_sources(aqueous_fullorder PRIVATE
  stokes.cpp
  flow_flux.cpp
  flow_basis.cpp
  flow_metrics.cpp
)
