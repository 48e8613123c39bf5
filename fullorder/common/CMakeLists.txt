target_sources(aqueous_fullorder PRIVATE
  progress.cpp
)
