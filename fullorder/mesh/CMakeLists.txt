target_sources(aqueous_fullorder PRIVATE
  mesh.cpp
  box_mesh.cpp
)
