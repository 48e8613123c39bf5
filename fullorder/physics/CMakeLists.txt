target_sources(aqueous_fullorder PRIVATE
  heat.cpp
)
