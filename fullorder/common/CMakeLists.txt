target_sources(aqueous_fullorder PRIVATE
  printable.cpp
  progress.cpp
)
